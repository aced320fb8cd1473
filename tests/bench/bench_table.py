#!/usr/bin/env python3
"""Runs model_bench (or reads its JSON output) and prints the table of the targets (docs/design.md, targets).

    bench_table.py --bench build/tests/bench/model_bench [--repetitions 10] [--markdown out.md]
    bench_table.py --json model_bench.json             # an earlier run's --benchmark_out
    bench_table.py --bench ... --smoke --expect-oracles ON   # ctest bench.model_smoke
    bench_table.py --bench ... --callgrind             # instruction counts (valgrind)

Times are the median over repetitions (Google Benchmark's "median" aggregate, or the median of
the single runs when there is no aggregate), CPU time by default (--time real for wall clock).
Timing never fails this script: only --smoke checks, and only that every benchmark ran, without
error, with a finite positive time. Python 3 standard library only.

--callgrind replaces the timings by instructions per call, which barely move on a loaded
machine: each benchmark runs alone under valgrind --tool=callgrind with a fixed number of
iterations (model_bench --icub_iterations), twice (N1 and N2, multiples of the 64 states), and
(Ir(N2) - Ir(N1)) / (N2 - N1) cancels the start-up, model loading and setup.
"""

import argparse
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

# Benchmark names (tests/bench/model_bench_*.cpp).
OURS = ["ours/rnea", "ours/nonlinear_effects", "ours/crba", "ours/aba", "ours/kinematics_bundle"]
MUJOCO = ["mujoco/rnea_bias", "mujoco/rnea_full", "mujoco/crba", "mujoco/aba_smooth_forward",
          "mujoco/aba_minimal_chain", "mujoco/kinematics_bundle",
          "mujoco/kinematics_bundle_jacobians"]
KDL = ["kdl/rnea_fixed_base", "kdl/kinematics_bundle"]

# Rows: (what, ours, MuJoCo, KDL, target us, target ratio). None = no such benchmark / target.
# The first four have targets (docs/design.md, targets); the rest are informational.
ROWS = [
    ("RNEA", "ours/rnea", "mujoco/rnea_bias", "kdl/rnea_fixed_base", 3.0, 0.5),
    ("CRBA", "ours/crba", "mujoco/crba", None, 2.0, 0.5),
    ("ABA", "ours/aba", "mujoco/aba_smooth_forward", None, 6.0, 0.7),
    ("kinematics bundle", "ours/kinematics_bundle", "mujoco/kinematics_bundle",
     "kdl/kinematics_bundle", 4.0, None),
]
INFO_ROWS = [
    ("RNEA vs mj_rne(flg_acc=1)", "ours/rnea", "mujoco/rnea_full", None, None, None),
    ("bias forces (nle vs mj_rne(flg_acc=0))", "ours/nonlinear_effects", "mujoco/rnea_bias",
     None, None, None),
    ("ABA vs minimal MuJoCo chain", "ours/aba", "mujoco/aba_minimal_chain", None, None, None),
    ("bundle vs MuJoCo + jacBody x2 + jacSubtreeCom", "ours/kinematics_bundle",
     "mujoco/kinematics_bundle_jacobians", None, None, None),
]
REL_ERR_WARN = 1e-6

UNIT_TO_US = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


def run_benchmark(exe, json_path, args):
    cmd = [exe, "--benchmark_out=" + json_path, "--benchmark_out_format=json"]
    if args.smoke:
        cmd += ["--benchmark_min_time=%g" % args.min_time, "--benchmark_repetitions=1"]
    else:
        cmd += ["--benchmark_min_time=%g" % args.min_time,
                "--benchmark_min_warmup_time=%g" % args.warmup,
                "--benchmark_repetitions=%d" % args.repetitions,
                "--benchmark_display_aggregates_only=true"]
        if args.interleave:
            cmd.append("--benchmark_enable_random_interleaving=true")
    if args.filter:
        cmd.append("--benchmark_filter=" + args.filter)
    cmd += args.extra
    print("+ " + " ".join(cmd), flush=True)
    result = subprocess.run(cmd, check=False)
    if result.returncode != 0:
        sys.exit("bench_table.py: %s exited with status %d" % (exe, result.returncode))


def callgrind_counts(exe, args):
    """{name: Stats} with instructions per call in place of microseconds."""
    valgrind = shutil.which("valgrind")
    if valgrind is None:
        sys.exit("bench_table.py: --callgrind needs valgrind on PATH")
    listed = subprocess.run([exe, "--benchmark_list_tests=true"] +
                            (["--benchmark_filter=" + args.filter] if args.filter else []),
                            check=True, capture_output=True, text=True).stdout.split()
    n1, n2 = args.callgrind_iterations
    stats = {}
    with tempfile.TemporaryDirectory(prefix="model_bench_callgrind_") as tmp:
        for name in listed:
            irs = []
            for n in (n1, n2):
                cmd = [valgrind, "--tool=callgrind",
                       "--callgrind-out-file=" + os.path.join(tmp, "callgrind.out"),
                       # Fixed iterations append "/iterations:N" to the name.
                       exe, "--benchmark_filter=^%s/iterations:%d$" % (re.escape(name), n),
                       "--icub_iterations=%d" % n]
                r = subprocess.run(cmd, check=False, capture_output=True, text=True)
                m = re.search(r"Collected\s*:\s*(\d+)", r.stderr)
                if r.returncode != 0 or m is None or name not in r.stdout:
                    sys.exit("bench_table.py: %s failed (status %d):\n%s" %
                             (" ".join(cmd), r.returncode, r.stderr[-2000:]))
                irs.append(int(m.group(1)))
            s = stats.setdefault(name, Stats())
            s.median = (irs[1] - irs[0]) / float(n2 - n1)
            s.runs = [s.median]
            print("%-40s %10.0f instructions per call" % (name, s.median), flush=True)
            if s.median <= 0:
                sys.exit("bench_table.py: %s: no instructions per call; did it run?" % name)
    return stats


class Stats:
    def __init__(self):
        self.runs = []        # per-repetition times, us
        self.median = None    # us, from the aggregate when present
        self.cv = None        # coefficient of variation over repetitions
        self.errors = []
        self.rel_err = None


def parse(json_path, time_key):
    with open(json_path, encoding="utf-8") as f:
        doc = json.load(f)
    stats = {}
    for b in doc.get("benchmarks", []):
        name = b.get("run_name", b["name"])
        s = stats.setdefault(name, Stats())
        if b.get("error_occurred"):
            s.errors.append(b.get("error_message", "error"))
            continue
        t = float(b[time_key]) * UNIT_TO_US[b.get("time_unit", "ns")]
        if "rel_err" in b and s.rel_err is None:
            s.rel_err = float(b["rel_err"])
        kind = b.get("run_type", "iteration")
        if kind == "aggregate":
            agg = b.get("aggregate_name")
            if agg == "median":
                s.median = t
            elif agg == "cv":
                s.cv = float(b[time_key])  # a fraction (time_unit is meaningless here)
        else:
            s.runs.append(t)
    for s in stats.values():
        if s.median is None and s.runs:
            s.median = statistics.median(s.runs)
        if s.cv is None and len(s.runs) > 1:
            mean = statistics.fmean(s.runs)
            s.cv = statistics.stdev(s.runs) / mean if mean > 0 else None
    return doc.get("context", {}), stats


def fmt_count(x):
    return "n/a" if x is None else "%.1fk" % (x / 1000.0)


def fmt(x, digits=2):
    return "n/a" if x is None else "%.*f" % (digits, x)


def value(stats, name):
    if name is None or name not in stats or stats[name].errors:
        return None
    return stats[name].median


def table_rows(stats, rows, with_verdict):
    out = []
    for what, ours_name, mj_name, kdl_name, target, target_ratio in rows:
        ours, mj, kdl = value(stats, ours_name), value(stats, mj_name), value(stats, kdl_name)
        ratio = ours / mj if ours is not None and mj is not None and mj > 0 else None
        verdict = ""
        if with_verdict:
            if ours is None:
                verdict = "no result"
            else:
                misses = []
                if target is not None and ours > target:
                    misses.append("time")
                if target_ratio is not None:
                    if ratio is None:
                        pass
                    elif ratio > target_ratio:
                        misses.append("ratio")
                if misses:
                    verdict = "MISS (" + ", ".join(misses) + ")"
                elif target_ratio is not None and ratio is None:
                    verdict = "time ok, ratio n/a"
                else:
                    verdict = "meets"
        out.append([what, fmt(ours), fmt(mj), fmt(ratio), fmt(kdl),
                    "<= %g" % target if target is not None else "-",
                    "<= %g" % target_ratio if target_ratio is not None else "-", verdict])
    return out


def markdown(header, rows):
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]
    line = lambda r: "| " + " | ".join(str(c).ljust(w) for c, w in zip(r, widths)) + " |"
    sep = "| " + " | ".join("-" * w for w in widths) + " |"
    return "\n".join([line(header), sep] + [line(r) for r in rows])


def report_callgrind(stats, n1, n2):
    header = ["what", "ours (Ir)", "MuJoCo (Ir)", "ratio ours/MuJoCo", "KDL (Ir)", "target ratio",
              "verdict (ratio only)"]
    rows = []
    for what, ours_name, mj_name, kdl_name, _target, target_ratio in ROWS + INFO_ROWS:
        ours, mj, kdl = value(stats, ours_name), value(stats, mj_name), value(stats, kdl_name)
        ratio = ours / mj if ours is not None and mj is not None and mj > 0 else None
        verdict = ""
        if target_ratio is not None and ratio is not None:
            verdict = "meets" if ratio <= target_ratio else "MISS (ratio)"
        rows.append([what, fmt_count(ours), fmt_count(mj), fmt(ratio), fmt_count(kdl),
                     "<= %g" % target_ratio if target_ratio is not None else "-", verdict])
    return ("## Model benchmarks: instructions per call (valgrind --tool=callgrind, "
            "(Ir(%d) - Ir(%d)) / %d)\n\n" % (n2, n1, n2 - n1) + markdown(header, rows) + "\n"
            "\nInstruction counts are not times (they ignore cache misses, dependency chains and "
            "SIMD width), but they are stable on a loaded machine.\n")


def report(context, stats, time_key):
    header = ["what", "ours (us)", "MuJoCo (us)", "ratio ours/MuJoCo", "KDL (us)", "target (us)",
              "target ratio", "verdict"]
    main = markdown(header, table_rows(stats, ROWS, True))
    info = markdown(header[:5], [r[:5] for r in table_rows(stats, INFO_ROWS, False)])
    detail_rows = []
    for name in sorted(stats):
        s = stats[name]
        detail_rows.append([name, fmt(s.median, 3), fmt(min(s.runs) if s.runs else None, 3),
                            "n/a" if s.cv is None else "%.1f%%" % (100 * s.cv),
                            str(len(s.runs)),
                            "n/a" if s.rel_err is None else "%.1e" % s.rel_err,
                            "; ".join(s.errors)])
    detail = markdown(["benchmark", "median (us)", "min (us)", "cv", "repetitions",
                       "rel_err vs ours", "error"], detail_rows)
    warnings = [name for name, s in stats.items()
                if s.rel_err is not None and not (s.rel_err <= REL_ERR_WARN)]
    lines = [
        "## Model benchmarks (nv = %s, %s random states, %s time, medians)" % (
            context.get("icub_nv", "?"), context.get("icub_states", "?"), time_key.split("_")[0]),
        "",
        "Host %s, %s CPUs at %s MHz, load average %s at the start, %s, oracles %s, build %s." % (
            context.get("host_name", "?"), context.get("num_cpus", "?"),
            context.get("mhz_per_cpu", "?"),
            " ".join("%.2f" % x for x in context.get("load_avg", [])) or "?",
            context.get("date", "?"), context.get("icub_oracles", "?"),
            context.get("icub_build", "?")),
        "",
        main,
        "",
        "Informational rows (no targets):",
        "",
        info,
        "",
        "Per benchmark (cv = stddev / mean over repetitions; rel_err = setup-time difference "
        "from our result on state 0, mapped to our conventions):",
        "",
        detail,
    ]
    if warnings:
        lines += ["", "WARNING: rel_err > %g for %s: that chain may not compute what ours does."
                  % (REL_ERR_WARN, ", ".join(sorted(warnings)))]
    return "\n".join(lines) + "\n"


def smoke_check(context, stats, expect_oracles):
    problems = []
    built = context.get("icub_oracles")
    if expect_oracles is not None and built != expect_oracles:
        problems.append("model_bench reports icub_oracles=%s, expected %s"
                        % (built, expect_oracles))
    expected = OURS + (MUJOCO + KDL if built == "ON" else [])
    for name in expected:
        s = stats.get(name)
        if s is None:
            problems.append("%s: missing" % name)
        elif s.errors:
            problems.append("%s: %s" % (name, "; ".join(s.errors)))
        elif s.median is None or not math.isfinite(s.median) or s.median <= 0:
            problems.append("%s: time %r is not a finite positive number" % (name, s.median))
    for name in sorted(set(stats) - set(expected)):
        problems.append("%s: unknown benchmark (update bench_table.py)" % name)
    if built != "ON":
        for name in MUJOCO + KDL:
            if name in stats:
                problems.append("%s present although icub_oracles=%s" % (name, built))
    return problems


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bench", help="model_bench executable to run")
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
    p.add_argument("--expect-oracles", choices=["ON", "OFF"],
                   help="with --smoke: fail unless model_bench was built with(out) the oracles")
    p.add_argument("--callgrind", action="store_true",
                   help="instruction counts under valgrind instead of timings (needs --bench)")
    p.add_argument("--callgrind-iterations", type=int, nargs=2, default=[256, 1280],
                   metavar=("N1", "N2"), help="iterations of the two callgrind runs")
    p.add_argument("extra", nargs="*", help="after --: more model_bench arguments")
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
        text = report_callgrind(callgrind_counts(args.bench, args), n1, n2)
        print()
        print(text, end="")
        if args.markdown:
            with open(args.markdown, "w", encoding="utf-8") as f:
                f.write(text)
            print("\n(written to %s)" % args.markdown)
        return 0

    json_path = args.json
    tmp = None
    if args.bench:
        if json_path is None:
            tmp = tempfile.NamedTemporaryFile(prefix="model_bench_", suffix=".json", delete=False)
            tmp.close()
            json_path = tmp.name
        run_benchmark(args.bench, json_path, args)
    elif json_path is None:
        p.error("give --bench (run model_bench) or --json (read an earlier run)")

    try:
        context, stats = parse(json_path, time_key)
    finally:
        if tmp is not None:
            os.unlink(tmp.name)

    text = report(context, stats, time_key)
    print()
    print(text, end="")
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write(text)
        print("\n(written to %s)" % args.markdown)

    if args.smoke:
        problems = smoke_check(context, stats, args.expect_oracles)
        if args.filter:
            problems = [x for x in problems if not x.endswith(": missing")]
        if problems:
            print("\nbench smoke FAILED:\n  " + "\n  ".join(problems), file=sys.stderr)
            return 1
        print("\nbench smoke: all %d benchmarks ran with finite times" % len(stats))
    return 0


if __name__ == "__main__":
    sys.exit(main())
