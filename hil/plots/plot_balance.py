#!/usr/bin/env python3
"""Plots an `icub-sil balance` CSV log (columns: hil/experiments/balance_command.hpp) into a PNG.

    plot_balance.py LOG.csv OUT.png

Panels over time: the CoM's y (true, estimated, reference) with the controller's phases shaded;
the ICP's and CoP's y with the left foot's lateral edges in single support; the feet's normal
forces; the right foot's clearance. The push is marked on every panel.
Exit status: 0 written, 3 matplotlib or numpy missing (icub-sil then warns and skips), 1 other
errors.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common  # noqa: E402

plt = plot_common.pyplot("plot_balance.py")
import numpy as np  # noqa: E402

PHASES = ["startup", "two feet", "CoM shift", "unload right", "lift right", "one foot", "step",
          "touchdown", "safe stop"]
PHASE_COLOURS = ["#dddddd", "#e8f1fb", "#fdf1dc", "#fbe3e3", "#efe4f7", "#e2f4e2", "#fff3b0",
                 "#d9f0f0", "#ff9999"]
SINGLE_SUPPORT = (4, 5, 6)


def main(argv):
    d, png_path = plot_common.read_log(argv, __doc__, "plot_balance.py")
    if d is None:
        return 1
    t = d["time_s"]
    phase = d["phase"].astype(int)
    mm = 1e3

    fig, ax = plt.subplots(4, 1, figsize=(11, 11), sharex=True,
                           gridspec_kw={"height_ratios": [3, 3, 2, 2]})

    # Phase spans: shaded on every panel, labelled on the first.
    change = np.flatnonzero(np.diff(phase)) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change, [len(t) - 1]))
    for a in ax:
        for s, e in zip(starts, ends):
            a.axvspan(t[s], t[e], color=PHASE_COLOURS[phase[s]], lw=0, zorder=0)
    for s, e in zip(starts, ends):
        if t[e] - t[s] > 0.15 * (t[-1] - t[0]) / len(starts):
            ax[0].text(0.5 * (t[s] + t[e]), 1.01, PHASES[phase[s]], ha="center", va="bottom",
                       fontsize=8, transform=ax[0].get_xaxis_transform())

    # The push window.
    push = np.hypot(d["push_fx_N"], d["push_fy_N"]) > 0
    if push.any():
        i = np.flatnonzero(push)
        for a in ax:
            a.axvspan(t[i[0]], t[i[-1]], color="red", alpha=0.25, lw=0, zorder=1)
        ax[0].annotate("push", (t[i[0]], 0.0), xycoords=("data", "axes fraction"),
                       xytext=(3, 3), textcoords="offset points", color="red", fontsize=8)

    a = ax[0]
    a.plot(t, d["com_y_m"] * mm, label="true", color="k")
    a.plot(t, d["com_est_y_m"] * mm, label="estimated", color="tab:blue", ls="--")
    a.plot(t, d["com_ref_y_m"] * mm, label="reference", color="tab:orange", ls=":")
    a.set_ylabel("CoM y [mm]")
    a.legend(loc="best", fontsize=8)

    a = ax[1]
    a.plot(t, d["icp_y_m"] * mm, label="ICP true", color="k")
    a.plot(t, d["icp_est_y_m"] * mm, label="ICP estimated", color="tab:blue", ls="--", lw=0.8)
    a.plot(t, d["cop_est_y_m"] * mm, label="CoP from F/T", color="tab:green", lw=0.8)
    a.plot(t, d["cop_qp_y_m"] * mm, label="CoP of the QP", color="tab:purple", ls=":", lw=0.8)
    single = np.isin(phase, SINGLE_SUPPORT)
    if single.any():
        lo = np.where(single, d["l_foot_y_min_m"] * mm, np.nan)
        hi = np.where(single, d["l_foot_y_max_m"] * mm, np.nan)
        a.plot(t, lo, color="tab:red", lw=1.5, label="left foot edges")
        a.plot(t, hi, color="tab:red", lw=1.5)
    a.set_ylabel("y [mm]")
    a.legend(loc="best", fontsize=8, ncol=3)

    a = ax[2]
    a.plot(t, d["l_fn_est_N"], label="left, estimated", color="tab:blue")
    a.plot(t, d["r_fn_est_N"], label="right, estimated", color="tab:orange")
    a.plot(t, d["l_fz_N"], label="left, true", color="tab:blue", ls=":", lw=0.8)
    a.plot(t, d["r_fz_N"], label="right, true", color="tab:orange", ls=":", lw=0.8)
    a.set_ylabel("normal force [N]")
    a.legend(loc="best", fontsize=8, ncol=2)

    a = ax[3]
    a.plot(t, d["r_clearance_m"] * mm, color="k")
    a.set_ylabel("right foot\nclearance [mm]")
    a.set_xlabel("time [s]")

    for a in ax:
        a.grid(True, lw=0.3)
        a.set_xlim(t[0], t[-1])
    fig.suptitle("icub-sil balance", fontsize=10)
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    return 0


if __name__ == "__main__":
    plot_common.run(main, "plot_balance.py")
