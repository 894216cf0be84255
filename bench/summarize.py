#!/usr/bin/python3
"""Markdown table of an rclrc_bench run.

Usage:
  build/bench/rclrc_bench --benchmark_repetitions=10 --benchmark_format=json > run.json
  /usr/bin/python3 bench/summarize.py run.json            (or '-' for stdin)

Per benchmark: the median and the max over repetitions of the per-call time (CPU time by default, --time real
for wall clock), the per-call p90/p99 from the sampled single-call timings (counters p90_ns/p99_ns, median over
repetitions), and the ratio of the median to the baseline's median measured in the same run
(default BM_KDL_RNE/panda).

Scaling: for every benchmark family with instances NAME/chainN (random chains of N joints), the exponent p of
time ~ c n^p, by least squares of log(median) on log(n), and its per-doubling ratios.
"""
import argparse
import json
import math
import re
import statistics
import sys

TO_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def load(path):
    with (sys.stdin if path == "-" else open(path)) as f:
        return json.load(f)


def collect(report, time_key):
    """name -> dict(times=[ns per repetition], p90=[...], p99=[...], median_agg=ns or None), in run order.

    Benchmarks timed with UseManualTime (names ending in /manual_time) report their manual time, which is
    real_time; their CPU time includes the untimed set-up of each iteration."""
    rows = {}
    for b in report["benchmarks"]:
        name = b.get("run_name", b["name"])
        key = "real_time" if name.endswith("/manual_time") else time_key
        row = rows.setdefault(name, {"times": [], "p90": [], "p99": [], "median_agg": None})
        if "error_message" in b:
            row["error"] = b["error_message"]
            continue
        scale = TO_NS[b.get("time_unit", "ns")]
        if b.get("run_type", "iteration") == "iteration":
            row["times"].append(b[key] * scale)
            for q in ("p90", "p99"):
                if q + "_ns" in b:
                    row[q].append(b[q + "_ns"])
        elif b.get("aggregate_name") == "median":
            row["median_agg"] = b[key] * scale
            for q in ("p90", "p99"):
                if q + "_ns" in b and not row[q]:
                    row[q].append(b[q + "_ns"])
    return rows


def fit_exponent(points):
    """Least-squares slope and intercept of log t on log n over [(n, t)]: t ~ exp(b) n^p, returns (p, b)."""
    xs = [math.log(n) for n, _ in points]
    ys = [math.log(t) for _, t in points]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    p = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return p, my - p * mx


def scaling(summary):
    """family -> sorted [(n, median ns)] over the NAME/chainN benchmarks with at least two sizes."""
    fams = {}
    for name, (med, _, _) in summary.items():
        m = re.fullmatch(r"(.+)/chain(\d+)", name)
        if m:
            fams.setdefault(m.group(1), []).append((int(m.group(2)), med))
    return {f: sorted(pts) for f, pts in fams.items() if len({n for n, _ in pts}) >= 2}


def fmt(x):
    return "—" if x is None else f"{x:,.0f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("json", help="output of --benchmark_format=json (or --benchmark_out), '-' for stdin")
    ap.add_argument("--baseline", default="BM_KDL_RNE/panda", help="benchmark the ratio column refers to")
    ap.add_argument("--time", choices=("cpu", "real"), default="cpu", help="CPU (default) or wall-clock time")
    args = ap.parse_args()

    report = load(args.json)
    rows = collect(report, args.time + "_time")
    summary = {}
    for name, r in rows.items():
        if r["times"]:
            summary[name] = (statistics.median(r["times"]), max(r["times"]), len(r["times"]))
        elif r["median_agg"] is not None:
            summary[name] = (r["median_agg"], None, None)
    base = summary.get(args.baseline, (None,))[0]

    ctx = report.get("context", {})
    print(
        f"{ctx.get('num_cpus', '?')} CPUs @ {ctx.get('mhz_per_cpu', '?')} MHz, load {ctx.get('load_avg', '?')}; "
        f"{args.time} time per call in ns; p90/p99 from sampled single calls (wall clock)."
    )
    print()
    print(f"| Benchmark | reps | median | max over reps | p90 per call | p99 per call | ratio to {args.baseline} |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, r in rows.items():
        if "error" in r:
            print(f"| {name} | — | error: {r['error']} | | | | |")
            continue
        if name not in summary:
            continue
        med, mx, reps = summary[name]
        p90 = statistics.median(r["p90"]) if r["p90"] else None
        p99 = statistics.median(r["p99"]) if r["p99"] else None
        ratio = f"{med / base:.2f}" if base else "—"
        print(f"| {name} | {reps or '—'} | {fmt(med)} | {fmt(mx)} | {fmt(p90)} | {fmt(p99)} | {ratio} |")

    fams = scaling(summary)
    if fams:
        print()
        print("Scaling on random chains (least squares of log median time on log n):")
        print()
        print("| Family | n | exponent p | time ratio per doubling of n |")
        print("|---|---|---:|---|")
        for fam, pts in fams.items():
            p, _ = fit_exponent(pts)
            doubling = ", ".join(f"{t1 / t0:.2f}" for (_, t0), (_, t1) in zip(pts, pts[1:]))
            print(f"| {fam} | {', '.join(str(n) for n, _ in pts)} | {p:.2f} | {doubling} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
