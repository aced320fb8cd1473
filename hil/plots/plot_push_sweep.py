#!/usr/bin/env python3
"""Plots an `icub-sil push-sweep` CSV table (columns: hil/experiments/push_sweep_command.hpp) into a PNG: per
direction (a panel each, four to a row, titled with the push's world x y), the largest impulse
recovered with stepping against the step time, the one-step bound J1 and 80% of it, and
balancing alone (with its bound J0).

    plot_push_sweep.py TABLE.csv OUT.png

Exit status: 0 written, 3 matplotlib or numpy missing (icub-sil then warns and skips), 1 other
errors.
"""
import csv
import math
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
    dirs = list(dict.fromkeys(r["direction"] for r in rows))
    cols = min(4, len(dirs))
    grid = (math.ceil(len(dirs) / cols), cols)
    fig, axes = plt.subplots(*grid, figsize=(4.2 * grid[1], 4 * grid[0]), squeeze=False)
    for ax in axes.flat[len(dirs):]:
        ax.set_visible(False)
    for ax, name in zip(axes.flat, dirs):
        on = [r for r in rows if r["direction"] == name and r["stepping"] == "1"]
        off = [r for r in rows if r["direction"] == name and r["stepping"] == "0"]
        on.sort(key=lambda r: float(r["step_time_s"]))
        T = [float(r["step_time_s"]) for r in on]
        ax.plot(T, [float(r["largest_recovered_Ns"]) for r in on], "o-", label="stepping")
        ax.plot(T, [float(r["j1_Ns"]) for r in on], "k--", label="J1 (one-step bound)")
        ax.plot(T, [0.8 * float(r["j1_Ns"]) for r in on], "k:", label="80% of J1")
        for r in off:
            ax.axhline(float(r["largest_recovered_Ns"]), color="C3", label="balancing alone")
            ax.axhline(float(r["j0_Ns"]), color="C3", ls=":", label="J0")
        first = next(r for r in rows if r["direction"] == name)
        ax.set_title(f"{name} ({float(first['dx']):+.2f}, {float(first['dy']):+.2f})")
        ax.set_xlabel("step time T (s)")
        ax.set_ylabel("largest impulse recovered (N s)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    plot_common.run(main, "plot_push_sweep.py")
