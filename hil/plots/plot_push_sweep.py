#!/usr/bin/env python3
"""Plots an `icub-sil push-sweep` CSV table (columns: hil/experiments/push_sweep_command.hpp) into a PNG: a
row of panels per stance (left, right, two-feet), a panel per direction (titled with the push's
world x y), the largest impulse recovered with stepping against the step time, the adaptive step
time as a star at its nominal T, the bounds J1 (one step) and J2 (two steps), and balancing alone
(with its bound J0). A CSV without the stance column (earlier sweeps) is the left foot's.

    plot_push_sweep.py TABLE.csv OUT.png

Exit status: 0 written, 3 matplotlib or numpy missing (icub-sil then warns and skips), 1 other
errors.
"""
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common  # noqa: E402

plt = plot_common.pyplot("plot_push_sweep.py")


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 1
    rows = list(csv.DictReader(open(argv[1], newline="")))
    if not rows:
        print(f"plot_push_sweep.py: {argv[1]}: no rows", file=sys.stderr)
        return 1
    for r in rows:
        r.setdefault("stance", "left")
        r.setdefault("adaptive", "0")
    stances = list(dict.fromkeys(r["stance"] for r in rows))
    dirs = list(dict.fromkeys(r["direction"] for r in rows))
    grid = (len(stances), len(dirs))
    fig, axes = plt.subplots(*grid, figsize=(3.6 * grid[1], 3.4 * grid[0]), squeeze=False)
    for i, stance in enumerate(stances):
        for k, name in enumerate(dirs):
            ax = axes[i][k]
            cell = [r for r in rows if r["stance"] == stance and r["direction"] == name]
            if not cell:
                ax.set_visible(False)
                continue
            on = [r for r in cell if r["stepping"] == "1" and r["adaptive"] != "1"]
            adaptive = [r for r in cell if r["stepping"] == "1" and r["adaptive"] == "1"]
            off = [r for r in cell if r["stepping"] == "0"]
            on.sort(key=lambda r: float(r["step_time_s"]))
            T = [float(r["step_time_s"]) for r in on]
            ax.plot(T, [float(r["largest_recovered_Ns"]) for r in on], "o-", label="stepping")
            ax.plot(T, [float(r["j1_Ns"]) for r in on], "k--x", ms=4, label="J1 (one step)")
            if on and "j2_Ns" in on[0]:
                ax.plot(T, [float(r["j2_Ns"]) for r in on], "k-.+", lw=0.8, ms=5,
                        label="J2 (two steps)")
            for r in adaptive:
                ax.plot(float(r["step_time_s"]), float(r["largest_recovered_Ns"]), "*", ms=11,
                        color="C2", label="adaptive T (nominal)")
            for r in off:
                ax.axhline(float(r["largest_recovered_Ns"]), color="C3", label="balancing alone")
                ax.axhline(float(r["j0_Ns"]), color="C3", ls=":", label="J0")
            first = cell[0]
            ax.set_title(f"{stance}: {name} ({float(first['dx']):+.2f}, {float(first['dy']):+.2f})",
                         fontsize=9)
            ax.set_xlabel("step time T (s)")
            if k == 0:
                ax.set_ylabel("largest impulse recovered (N s)")
            if i == 0 and k == 0:
                ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=90)
    return 0


if __name__ == "__main__":
    plot_common.run(main, "plot_push_sweep.py")
