#!/usr/bin/env python3
"""Plots an `icub-sil push-recovery` CSV log (columns: hil/experiments/push_recovery_command.hpp) into a PNG:
the paper's figures.

    plot_push_recovery.py LOG.csv OUT.png

Panels: (1) the ICP's y with the support hull's lateral extent (the feet in contact) and the
push, every trigger and touchdown; (2) the capture point at touchdown as predicted tick by tick
during each swing (x and y; for the planned touchdown plus StepConfig::capture_lead_s, with the
CoP held on the stance foot, so beyond the ICP the landed foot then stops) against the actual
ICP at each touchdown, with the step target; (3) the CoM and ICP seen from above with the feet
before the push and each landed foot, numbered; (4) each step's swing foot (the one the stance
column does not name): y and height against its reference.
Exit status: 0 written, 3 matplotlib or numpy missing (icub-sil then warns and skips), 1 other
errors.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common  # noqa: E402

plt = plot_common.pyplot("plot_push_recovery.py")
from matplotlib.patches import Rectangle  # noqa: E402
import numpy as np  # noqa: E402

STEP, TOUCHDOWN, ONE_FOOT = 6, 7, 5
CONTACT_N = 5.0  # a foot carrying more than this is part of the support


def first_time(t, mask):
    idx = np.flatnonzero(mask)
    return t[idx[0]] if idx.size else None


def starts(mask):
    """Indices where mask turns true."""
    m = mask.astype(int)
    return np.flatnonzero(np.diff(np.concatenate(([0], m))) == 1)


def mark_events(ax, ev):
    if ev["push"] is not None:
        ax.axvspan(ev["push"], ev["push_end"], color="#f4a6a6", alpha=0.5, lw=0, label="push")
    for key, style, label in (("triggers", "--", "trigger"), ("touchdowns", ":", "touchdown")):
        for n, tk in enumerate(ev[key]):
            ax.axvline(tk, color="k", ls=style, lw=1.0, label=label if n == 0 else None)


def foot_box(ax, d, i, prefix, **kw):
    x0, x1 = d[prefix + "_x_min_m"][i], d[prefix + "_x_max_m"][i]
    y0, y1 = d[prefix + "_y_min_m"][i], d[prefix + "_y_max_m"][i]
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, **kw))


def main(argv):
    d, png_path = plot_common.read_log(argv, __doc__, "plot_push_recovery.py")
    if d is None:
        return 1
    t, phase = d["time_s"], d["phase"].astype(int)
    push_on = np.hypot(d["push_fx_N"], d["push_fy_N"]) > 0.0
    steps = starts(phase == STEP)          # each swing's first tick
    landings = starts(phase == TOUCHDOWN)  # each touchdown's first tick
    ev = {"push": first_time(t, push_on), "triggers": t[steps], "touchdowns": t[landings]}
    ev["push_end"] = t[np.flatnonzero(push_on)[-1]] if ev["push"] is not None else None
    t0 = (ev["push"] if ev["push"] is not None else t[0]) - 1.0
    win = t >= t0

    fig, axes = plt.subplots(2, 2, figsize=(13, 9))
    (a1, a2), (a3, a4) = axes

    # (1) ICP y in the support hull.
    left_in = d["l_fz_N"] > CONTACT_N
    right_in = d["r_fz_N"] > CONTACT_N
    lo = np.where(right_in, np.minimum(d["l_foot_y_min_m"], d["r_foot_y_min_m"]),
                  d["l_foot_y_min_m"])
    hi = np.where(right_in, np.maximum(d["l_foot_y_max_m"], d["r_foot_y_max_m"]),
                  d["l_foot_y_max_m"])
    lo = np.where(left_in | right_in, lo, np.nan)
    hi = np.where(left_in | right_in, hi, np.nan)
    a1.fill_between(t[win], lo[win], hi[win], color="#cfe3cf", step="post",
                    label="support hull (feet in contact)")
    a1.plot(t[win], d["icp_y_m"][win], color="C3", label="ICP (true)")
    a1.plot(t[win], d["icp_est_y_m"][win], color="C3", ls="--", lw=0.8, label="ICP (estimated)")
    a1.plot(t[win], d["cop_est_y_m"][win], color="C0", lw=0.8, label="CoP (F/T)")
    mark_events(a1, ev)
    a1.set_xlabel("time (s)")
    a1.set_ylabel("y (m)")
    a1.set_title("ICP y and the support polygon")
    a1.legend(fontsize=7, loc="lower left")

    # (2) Predicted capture point at touchdown, tick by tick (NaN between swings).
    sw = phase == STEP
    if sw.any():
        ts = t[sw]
        for axis, colour in (("x", "C0"), ("y", "C1")):
            a2.plot(t, d["cp_pred_" + axis + "_m"], color=colour,
                    label=f"predicted CP (touchdown + lead, stance CoP), {axis}")
            a2.plot(t, np.where(sw, d["target_" + axis + "_m"], np.nan), color=colour, ls=":",
                    label=f"step target (swing sole), {axis}")
            a2.plot(t[landings], d["icp_" + axis + "_m"][landings], "o", color=colour, ms=5,
                    mfc="none", label=f"actual ICP at each touchdown, {axis}")
        a2.set_xlim(ts[0] - 0.05, ts[-1] + 0.1)
    else:
        a2.text(0.5, 0.5, "no step taken", ha="center", va="center", transform=a2.transAxes)
    a2.set_xlabel("time (s)")
    a2.set_ylabel("m")
    a2.set_title("capture point at touchdown: predicted tick by tick vs actual")
    a2.legend(fontsize=7)

    # (3) CoM and ICP from above, with the feet.
    i_push = np.flatnonzero(win)[0]
    foot_box(a3, d, i_push, "l_foot", ec="k", lw=1.2)
    foot_box(a3, d, i_push, "r_foot", ec="0.6", lw=1.0, ls="--")
    for n, k in enumerate(landings):
        swing = "l_foot" if d["stance"][k] == 1 else "r_foot"
        foot_box(a3, d, k, swing, ec="C2", lw=1.2)
        a3.annotate(str(n + 1), (0.5 * (d[swing + "_x_min_m"][k] + d[swing + "_x_max_m"][k]),
                                 0.5 * (d[swing + "_y_min_m"][k] + d[swing + "_y_max_m"][k])),
                    color="C2", ha="center", va="center", fontsize=8)
    a3.plot(d["com_x_m"][win], d["com_y_m"][win], color="C0", label="CoM (true)")
    a3.plot(d["com_ref_x_m"][win], d["com_ref_y_m"][win], color="C0", ls=":", lw=0.8,
            label="CoM reference")
    a3.plot(d["icp_x_m"][win], d["icp_y_m"][win], color="C3", lw=0.8, label="ICP (true)")
    a3.plot(d["com_x_m"][-1], d["com_y_m"][-1], "o", color="C0", ms=4, label="CoM at the end")
    a3.set_aspect("equal", adjustable="datalim")
    a3.set_xlabel("x (m)")
    a3.set_ylabel("y (m)")
    a3.set_title("CoM from above (feet at the push; each landed foot, numbered)")
    a3.legend(fontsize=7)

    # (4) Each step's swing foot: the sole the stance column does not name.
    left_swings = d["stance"] == 1
    swing_y = np.where(left_swings, d["l_sole_y_m"], d["r_sole_y_m"])
    swing_z = np.where(left_swings, d["l_sole_z_m"], d["r_sole_z_m"])
    a4.plot(t[win], swing_y[win], color="C1", label="swing sole y")
    a4.plot(t[win], d["swing_ref_y_m"][win], color="C1", ls=":", label="swing reference y")
    a4.set_ylabel("y (m)")
    a4b = a4.twinx()
    a4b.plot(t[win], swing_z[win], color="C2", label="swing sole z")
    a4b.plot(t[win], d["swing_ref_z_m"][win], color="C2", ls=":", label="swing reference z")
    a4b.set_ylabel("z (m)")
    mark_events(a4, ev)
    a4.set_xlabel("time (s)")
    a4.set_title("swing foot (the stance column's other foot)")
    h1, l1 = a4.get_legend_handles_labels()
    h2, l2 = a4b.get_legend_handles_labels()
    a4.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right")

    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    return 0


if __name__ == "__main__":
    plot_common.run(main, "plot_push_recovery.py")
