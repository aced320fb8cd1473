#!/usr/bin/env python3
"""Runs control_bench (or reads its JSON output) and prints the controller's timing table.

    control_bench_table.py --bench build/tests/bench/control_bench [--repetitions 10] [--markdown m]
    control_bench_table.py --json control_bench.json          # an earlier run's --benchmark_out
    control_bench_table.py --bench ... --smoke                # ctest bench.control_smoke
    control_bench_table.py --bench ... --callgrind            # instructions per tick (valgrind)

Rows: one whole controller tick (Controller::update) per window of the recorded balancing sequence
(two feet, unloading the right foot, lifting it, one foot), with its estimator and contact-wrench
problem stages where control_bench has them, and the contact-wrench QP on its synthetic set
(control_bench.cpp). Times are the median over repetitions of CPU time (--time real: wall clock).
Targets: a whole tick <= 30 us (50 us while stepping), the QP <= 5 us (6 variables) and <= 10 us (12).
Timing never fails this script: only --smoke checks, and only that every benchmark ran without
error, with a finite positive time. The run, parse and callgrind helpers are bench_table.py's.

--callgrind: each benchmark alone under valgrind --tool=callgrind with N1 and N2 iterations
(default 1000 and 2000: each window is 1000 ticks, so the difference is one whole pass over it,
plus one copy of the starting object when the window wraps); (Ir(N2) - Ir(N1)) / (N2 - N1)
cancels start-up, the recording and setup.
"""

import argparse
import json
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_table  # noqa: E402  (the model benchmark's script: run, parse, callgrind, markdown)

WINDOWS = [("two_feet", "two-feet balance"), ("unload", "unloading the right foot"),
           ("lift", "lifting the right foot"), ("one_foot", "one-foot balance"),
           ("step", "stepping (the swing)"), ("touchdown", "touchdown and recentring")]
STAGED = ["two_feet", "one_foot"]  # windows with estimator and wrench-problem benchmarks
TICK_TARGET_US = {"step": 50.0, "touchdown": 50.0}  # stepping; the others 30 us
DISTRIBUTION = "BM_ControllerTickDistribution/stepping"
DISTRIBUTION_TARGETS_US = {"p50_us": 50.0, "p999_us": 100.0}
QP_ROWS = [("6 variables, 12 rows (one foot)", "BM_Qp6", 5.0),
           ("12 variables, 24 rows (two feet)", "BM_Qp12", 10.0)]
COUNTERS = ["qp_iters", "window_ticks", "iters", "active", "ticks", "p50_us", "p99_us",
            "p999_us", "max_us"]


def tick(w):
    return "BM_ControllerTick/" + w


def estimator(w):
    return "BM_EstimatorUpdate/" + w


def wrench(w):
    return "BM_ContactWrenchProblem/" + w


def expected_names():
    names = [q + "/" + s for _, q, _ in QP_ROWS for s in ("cold", "warm")]
    names += [tick(w) for w, _ in WINDOWS]
    names.append(DISTRIBUTION)
    for w in STAGED:
        names += [estimator(w), wrench(w)]
    return names


def counters(json_path):
    """{name: {counter: value}} from the first non-aggregate run of each benchmark."""
    with open(json_path, encoding="utf-8") as f:
        doc = json.load(f)
    out = {}
    for b in doc.get("benchmarks", []):
        if b.get("run_type", "iteration") == "aggregate" or b.get("error_occurred"):
            continue
        name = b.get("run_name", b["name"])
        if name not in out:
            out[name] = {k: float(b[k]) for k in COUNTERS if k in b}
    return out


def fmt(x, timed):
    if x is None:
        return "n/a"
    return "%.2f" % x if timed else "%.1fk" % (x / 1000.0)


def verdict(x, target, timed):
    if not timed or target is None:
        return "-"
    if x is None:
        return "no result"
    return "meets" if x <= target else "MISS"


def report(context, stats, cnt, time_key, timed=True):
    unit = "us" if timed else "Ir"
    v = lambda name: bench_table.value(stats, name)
    rows = []
    for w, what in WINDOWS:
        t, e, q = v(tick(w)), v(estimator(w)), v(wrench(w))
        rest = t - e - q if None not in (t, e, q) else None
        c = cnt.get(tick(w), {})
        rows.append([what + " (%s)" % w, fmt(t, timed), fmt(e, timed), fmt(q, timed),
                     fmt(rest, timed),
                     "%.2f" % c["qp_iters"] if "qp_iters" in c else "n/a",
                     "%.0f" % c["window_ticks"] if "window_ticks" in c else "n/a",
                     "<= %g" % TICK_TARGET_US.get(w, 30.0) if timed else "-",
                     verdict(t, TICK_TARGET_US.get(w, 30.0), timed)])
    header = ["controller tick", "tick (%s)" % unit, "estimator (%s)" % unit,
              "wrench problem (%s)" % unit, "rest (%s)" % unit, "QP iterations per tick",
              "ticks", "target (us)", "verdict"]
    qp_rows = []
    for what, name, target in QP_ROWS:
        cold, warm = v(name + "/cold"), v(name + "/warm")
        c = cnt.get(name + "/warm", {})
        known = [x for x in (cold, warm) if x is not None]
        qp_rows.append([what, fmt(cold, timed), fmt(warm, timed),
                        "%.2f" % c["iters"] if "iters" in c else "n/a",
                        "<= %g" % target if timed else "-",
                        verdict(max(known) if known else None, target, timed)])
    qp_header = ["contact-wrench QP, synthetic set", "cold (%s)" % unit, "warm (%s)" % unit,
                 "iterations (warm)", "target (us)", "verdict"]
    if not timed:  # no counters, targets or verdicts for instruction counts
        header, rows = header[:5], [r[:5] for r in rows]
        qp_header, qp_rows = qp_header[:3], [r[:3] for r in qp_rows]
    if timed:
        title = "## Controller benchmarks (%s time, medians over repetitions)\n" % (
            time_key.split("_")[0])
    else:
        title = "## Controller benchmarks: instructions per tick / solve (callgrind)\n"
    lines = [title]
    if timed:
        lines.append("Host %s, %s CPUs at %s MHz, load average %s at the start, %s, build %s.\n" % (
            context.get("host_name", "?"), context.get("num_cpus", "?"),
            context.get("mhz_per_cpu", "?"),
            " ".join("%.2f" % x for x in context.get("load_avg", [])) or "?",
            context.get("date", "?"), context.get("icub_build", "?")))
    lines += [bench_table.markdown(header, rows), "",
              "rest = tick - estimator - wrench problem: kinematics, CRBA, bias forces, the "
              "whole-body torques, references and safety.", "",
              bench_table.markdown(qp_header, qp_rows), ""]
    if timed:
        c = cnt.get(DISTRIBUTION, {})
        dist_rows = [[k.replace("_us", ""), "%.1f" % c[k] if k in c else "n/a",
                      "<= %g" % DISTRIBUTION_TARGETS_US[k] if k in DISTRIBUTION_TARGETS_US else "-",
                      verdict(c.get(k), DISTRIBUTION_TARGETS_US.get(k), True)
                      if k in DISTRIBUTION_TARGETS_US else "-"]
                     for k in ("p50_us", "p99_us", "p999_us", "max_us")]
        lines += ["Per-tick wall-clock distribution while stepping (%s ticks of step + touchdown, "
                  "each timed alone; a loaded machine's preemptions land in the tail):" %
                  ("%.0f" % c["ticks"] if "ticks" in c else "n/a"), "",
                  bench_table.markdown(["quantile", "tick (us)", "target (us)", "verdict"],
                                       dist_rows), ""]
        detail_rows = []
        for name in sorted(stats):
            s = stats[name]
            c = cnt.get(name, {})
            detail_rows.append([name, "%.3f" % s.median if s.median is not None else "n/a",
                                "%.3f" % min(s.runs) if s.runs else "n/a",
                                "n/a" if s.cv is None else "%.1f%%" % (100 * s.cv),
                                str(len(s.runs)),
                                ", ".join("%s=%g" % (k, c[k]) for k in COUNTERS if k in c),
                                "; ".join(s.errors)])
        lines += ["Per benchmark (cv = stddev / mean over repetitions; counters of the first "
                  "repetition):", "",
                  bench_table.markdown(["benchmark", "median (us)", "min (us)", "cv",
                                        "repetitions", "counters", "error"], detail_rows), ""]
    return "\n".join(lines)


def smoke_check(stats):
    problems = []
    expected = expected_names()
    for name in expected:
        s = stats.get(name)
        if s is None:
            problems.append("%s: missing" % name)
        elif s.errors:
            problems.append("%s: %s" % (name, "; ".join(s.errors)))
        elif s.median is None or not math.isfinite(s.median) or s.median <= 0:
            problems.append("%s: time %r is not a finite positive number" % (name, s.median))
    for name in sorted(set(stats) - set(expected)):
        problems.append("%s: unknown benchmark (update control_bench_table.py)" % name)
    return problems


def write(text, path):
    print()
    print(text, end="")
    if path:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        print("\n(written to %s)" % path)


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bench", help="control_bench executable to run")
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
                   help="one short run; fail unless every benchmark gives a finite time")
    p.add_argument("--callgrind", action="store_true",
                   help="instructions per tick / solve under valgrind instead of timings")
    p.add_argument("--callgrind-iterations", type=int, nargs=2, default=[1000, 2000],
                   metavar=("N1", "N2"), help="iterations of the two callgrind runs")
    p.add_argument("extra", nargs="*", help="after --: more control_bench arguments")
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
        if not args.filter:
            # One iteration of the distribution replays 2300 ticks: a wall-clock report only.
            args.filter = "-" + DISTRIBUTION
        stats = bench_table.callgrind_counts(args.bench, args)
        text = report({}, stats, {}, time_key, timed=False)
        text += ("\n(Ir(%d) - Ir(%d)) / %d. Instruction counts are not times, but they are "
                 "stable on a loaded machine.\n" % (n2, n1, n2 - n1))
        write(text, args.markdown)
        return 0

    json_path = args.json
    tmp = None
    if args.bench:
        if json_path is None:
            tmp = tempfile.NamedTemporaryFile(prefix="control_bench_", suffix=".json",
                                              delete=False)
            tmp.close()
            json_path = tmp.name
        bench_table.run_benchmark(args.bench, json_path, args)
    elif json_path is None:
        p.error("give --bench (run control_bench) or --json (read an earlier run)")
    try:
        context, stats = bench_table.parse(json_path, time_key)
        cnt = counters(json_path)
    finally:
        if tmp is not None:
            os.unlink(tmp.name)

    write(report(context, stats, cnt, time_key), args.markdown)
    if args.smoke:
        problems = smoke_check(stats)
        if args.filter:
            problems = [x for x in problems if not x.endswith(": missing")]
        if problems:
            print("\ncontrol bench smoke FAILED:\n  " + "\n  ".join(problems), file=sys.stderr)
            return 1
        print("\ncontrol bench smoke: all %d benchmarks ran with finite times" % len(stats))
    return 0


if __name__ == "__main__":
    sys.exit(main())
