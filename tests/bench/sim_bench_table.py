#!/usr/bin/env python3
"""Runs sim_bench (or reads its JSON output) and prints the simulator row of the targets (docs/design.md).

    sim_bench_table.py --bench build/tests/bench/sim_bench [--repetitions 10] [--markdown out.md]
    sim_bench_table.py --json sim_bench.json               # an earlier run's --benchmark_out
    sim_bench_table.py --bench ... --smoke --expect-oracles ON   # ctest bench.sim_smoke
    sim_bench_table.py --bench ... --callgrind             # instructions per period (valgrind)

One benchmark iteration is one 1 ms controller period (SimConfig::substeps physics steps) of iCub
standing on both feet with 8 contacts: ours (sim/ours_period) and MuJoCo 2.2.2 with its own
contacts at the same physics step (sim/mujoco_period). The real-time factor is simulated seconds
per second of CPU time (--time real: wall clock), from the median over repetitions. Targets:
>= 20x real time, and not slower than MuJoCo. Timing never fails this script: only --smoke
checks, and only that each benchmark ran without error, with a finite positive time, standing on
8 contacts. The run, parse and callgrind helpers are bench_table.py's (same folder).
"""

import argparse
import json
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_table  # noqa: E402  (the model benchmark's script: run, parse, callgrind, markdown)

OURS = "sim/ours_period"
MUJOCO = "sim/mujoco_period"
TARGET_RTF = 20.0
TARGET_RATIO = 1.0
COUNTERS = ["contacts", "slipping", "constraint_rows", "base_drop_mm", "sim_s"]


def counters(json_path):
    """{name: {counter: value}} from the first non-aggregate run of each benchmark."""
    with open(json_path, encoding="utf-8") as f:
        doc = json.load(f)
    out = {}
    for b in doc.get("benchmarks", []):
        if b.get("run_type", "iteration") == "aggregate" or b.get("error_occurred"):
            continue
        name = b.get("run_name", b["name"])
        if name in out:
            continue
        out[name] = {k: float(b[k]) for k in COUNTERS if k in b}
    return out


def fmt(x, digits=2):
    return "n/a" if x is None else "%.*f" % (digits, x)


def report(context, stats, cnt, time_key, unit="us"):
    period_s = float(context.get("icub_period_s", "0.001"))
    substeps = int(context.get("icub_substeps", "4"))
    ours = bench_table.value(stats, OURS)
    mj = bench_table.value(stats, MUJOCO)
    timed = unit == "us"

    def rtf(t):
        return period_s / (t * 1e-6) if timed and t is not None and t > 0 else None

    ratio = ours / mj if ours is not None and mj is not None and mj > 0 else None
    verdict = "no result"
    if ours is not None:
        misses = []
        if timed and rtf(ours) < TARGET_RTF:
            misses.append("real-time factor")
        if ratio is not None and ratio > TARGET_RATIO:
            misses.append("ratio")
        verdict = "MISS (" + ", ".join(misses) + ")" if misses else (
            "meets" if ratio is not None else "rtf ok, ratio n/a")
    per = "(us)" if timed else "(Ir)"
    digits = 2 if timed else 0
    header = ["simulator", "per period " + per, "per physics step " + per, "real-time factor",
              "ratio ours/MuJoCo", "contacts", "target", "verdict"]
    rows = []
    for label, name, t in [("ours (sim::Simulator::step)", OURS, ours),
                           ("MuJoCo 2.2.2 (%d x mj_step)" % substeps, MUJOCO, mj)]:
        is_ours = name == OURS
        c = cnt.get(name, {})
        rows.append([label, fmt(t, digits), fmt(t / substeps if t is not None else None, digits),
                     fmt(rtf(t), 1) + ("x" if rtf(t) is not None else ""),
                     fmt(ratio) if is_ours else "-",
                     fmt(c.get("contacts"), 0) if c else "n/a",
                     (">= %gx, <= %g" % (TARGET_RTF, TARGET_RATIO)) if is_ours else "-",
                     verdict if is_ours else ""])
    detail_rows = []
    for name in sorted(stats):
        s = stats[name]
        c = cnt.get(name, {})
        detail_rows.append([name, fmt(s.median, 3), fmt(min(s.runs) if s.runs else None, 3),
                            "n/a" if s.cv is None else "%.1f%%" % (100 * s.cv), str(len(s.runs)),
                            ", ".join("%s=%g" % (k, c[k]) for k in COUNTERS if k in c),
                            "; ".join(s.errors)])
    title = ("## Simulator benchmark: iCub standing on both feet, 8 contacts, physics step %g ms "
             "(%d per %g ms period), %s\n" % (1e3 * period_s / substeps, substeps, 1e3 * period_s,
                                             ("%s time, medians" % time_key.split("_")[0])
                                             if timed else "instructions per call (callgrind)"))
    lines = [title]
    if timed:
        lines.append("Host %s, %s CPUs at %s MHz, load average %s at the start, %s, oracles %s, "
                     "build %s.\n" % (
                         context.get("host_name", "?"), context.get("num_cpus", "?"),
                         context.get("mhz_per_cpu", "?"),
                         " ".join("%.2f" % x for x in context.get("load_avg", [])) or "?",
                         context.get("date", "?"), context.get("icub_oracles", "?"),
                         context.get("icub_build", "?")))
    lines += [bench_table.markdown(header, rows), ""]
    if timed:
        lines += ["Per benchmark (cv = stddev / mean over repetitions; counters at the end of the "
                  "first repetition: contacts active, corners slipping, MuJoCo constraint rows, "
                  "base height lost since the start, simulated seconds):", "",
                  bench_table.markdown(["benchmark", "median (us)", "min (us)", "cv",
                                        "repetitions", "counters", "error"], detail_rows)]
    return "\n".join(lines) + "\n"


def smoke_check(context, stats, cnt, expect_oracles):
    problems = []
    built = context.get("icub_oracles")
    if expect_oracles is not None and built != expect_oracles:
        problems.append("sim_bench reports icub_oracles=%s, expected %s" % (built, expect_oracles))
    expected = [OURS] + ([MUJOCO] if built == "ON" else [])
    for name in expected:
        s = stats.get(name)
        if s is None:
            problems.append("%s: missing" % name)
        elif s.errors:
            problems.append("%s: %s" % (name, "; ".join(s.errors)))
        elif s.median is None or not math.isfinite(s.median) or s.median <= 0:
            problems.append("%s: time %r is not a finite positive number" % (name, s.median))
        elif cnt.get(name, {}).get("contacts") != 8:
            problems.append("%s: %r contacts, expected 8" % (name, cnt.get(name, {}).get("contacts")))
    for name in sorted(set(stats) - set(expected)):
        problems.append("%s: unexpected benchmark (update sim_bench_table.py)" % name)
    return problems


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bench", help="sim_bench executable to run")
    p.add_argument("--json", help="JSON file: written by --bench, read otherwise")
    p.add_argument("--markdown", help="write the tables as markdown to this file")
    p.add_argument("--repetitions", type=int, default=10)
    p.add_argument("--min-time", type=float, default=None,
                   help="seconds per repetition (default 0.1; 0.01 with --smoke)")
    p.add_argument("--warmup", type=float, default=0.05, help="warm-up seconds per benchmark")
    p.add_argument("--no-interleave", dest="interleave", action="store_false",
                   help="run the repetitions of one benchmark back to back")
    p.add_argument("--filter", help="--benchmark_filter regex")
    p.add_argument("--time", choices=["cpu", "real"], default="cpu")
    p.add_argument("--smoke", action="store_true",
                   help="one short run; fail unless each benchmark ran and stood on 8 contacts")
    p.add_argument("--expect-oracles", choices=["ON", "OFF"],
                   help="with --smoke: fail unless sim_bench was built with(out) MuJoCo")
    p.add_argument("--callgrind", action="store_true",
                   help="instructions per period under valgrind instead of timings")
    p.add_argument("--callgrind-iterations", type=int, nargs=2, default=[200, 1000],
                   metavar=("N1", "N2"), help="iterations (periods) of the two callgrind runs")
    p.add_argument("extra", nargs="*", help="after --: more sim_bench arguments")
    args = p.parse_args()
    if args.min_time is None:
        args.min_time = 0.01 if args.smoke else 0.1
    time_key = "cpu_time" if args.time == "cpu" else "real_time"

    if args.callgrind:
        if not args.bench or args.smoke:
            p.error("--callgrind needs --bench and excludes --smoke")
        n1, n2 = args.callgrind_iterations
        if not 0 < n1 < n2:
            p.error("--callgrind-iterations wants 0 < N1 < N2")
        stats = bench_table.callgrind_counts(args.bench, args)
        context = {"icub_period_s": "0.001", "icub_substeps": "4"}
        text = report(context, stats, {}, time_key, unit="Ir")
        text += ("\n(Ir(%d) - Ir(%d)) / %d: the settling before timing cancels. Instruction "
                 "counts are not times, but they are stable on a loaded machine.\n"
                 % (n2, n1, n2 - n1))
        print()
        print(text, end="")
        if args.markdown:
            with open(args.markdown, "w", encoding="utf-8") as f:
                f.write(text)
        return 0

    json_path = args.json
    tmp = None
    if args.bench:
        if json_path is None:
            tmp = tempfile.NamedTemporaryFile(prefix="sim_bench_", suffix=".json", delete=False)
            tmp.close()
            json_path = tmp.name
        bench_table.run_benchmark(args.bench, json_path, args)
    elif json_path is None:
        p.error("give --bench (run sim_bench) or --json (read an earlier run)")
    try:
        context, stats = bench_table.parse(json_path, time_key)
        cnt = counters(json_path)
    finally:
        if tmp is not None:
            os.unlink(tmp.name)

    text = report(context, stats, cnt, time_key)
    print()
    print(text, end="")
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(text)
        print("\n(written to %s)" % args.markdown)

    if args.smoke:
        problems = smoke_check(context, stats, cnt, args.expect_oracles)
        if args.filter:
            problems = [x for x in problems if not x.endswith(": missing")]
        if problems:
            print("\nsim bench smoke FAILED:\n  " + "\n  ".join(problems), file=sys.stderr)
            return 1
        print("\nsim bench smoke: %d benchmarks ran, standing on 8 contacts" % len(stats))
    return 0


if __name__ == "__main__":
    sys.exit(main())
