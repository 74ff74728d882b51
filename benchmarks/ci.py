#!/usr/bin/python3
"""The CI benchmark step: a few Google Benchmark figures as ratios to a reference workload.

CI machines are shared and differ in speed from run to run, so an absolute time says little
about the code. Each figure here is divided by the time of a fixed reference workload
(benchmarks/reference_benchmark.cc) measured in the same run, before and after the figures
(their mean), and that ratio is compared with a committed baseline. Only a gross regression
fails: a ratio more than THRESHOLD (default 2) times its baseline.

  benchmarks/ci.py                      run the figures (build/), write the results, compare
  benchmarks/ci.py --update-baseline    run them and write the ratios as the new baseline
  benchmarks/ci.py --compare RESULTS    compare a results file already written (no run)

Writes benchmarks/results/latest.json (every figure: time, its kind, ratio). Exits 0 when no
figure regressed, 1 on a regression (each named with its ratio and the baseline's), 2 on bad
use (a missing benchmark binary, an unreadable file). docs/performance.md says when to update
the baseline.
"""

import argparse
import datetime
import json
import os
import pathlib
import platform
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent

# The figures: (name, binary, filter, time kind). The time kind is "cpu" for single-threaded
# figures and "real" for the sweep, whose work runs on worker threads.
FIGURES = [
    ("contact_kernel", "contact_benchmark", "BM_CondyleOnPlateau/spacing_cmm:50/mode:1$", "cpu"),
    ("right_hand_side", "engine_benchmark", "BM_RightHandSide$", "cpu"),
    ("short_bend", "engine_benchmark", "BM_DeepKneeBendTo60/", "cpu"),
    ("sweep_four_variants", "sweep_benchmark", "BM_SweepFourVariants/", "real"),
]
REFERENCE = ("reference", "reference_benchmark", "BM_ReferenceWorkload")

UNIT_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def run_benchmark(build, binary, pattern):
    """Runs one benchmark binary with a filter; returns its first result (a dict)."""
    exe = pathlib.Path(build) / "benchmarks" / binary
    if not exe.exists():
        raise FileNotFoundError(f"{exe}: missing (build with -DGENU_BUILD_BENCHMARKS=ON)")
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        subprocess.run([str(exe), f"--benchmark_filter={pattern}", "--benchmark_format=console",
                        f"--benchmark_out={out.name}", "--benchmark_out_format=json"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        text = open(out.name).read()
        results = json.loads(text)["benchmarks"] if text.strip() else []
    if not results:
        raise RuntimeError(f"{binary}: no benchmark matches {pattern}")
    return results[0]


def time_ns(result, kind):
    return result[f"{kind}_time"] * UNIT_NS[result.get("time_unit", "ns")]


def run_figures(build):
    """Times the reference, the figures, then the reference again; returns the results dict."""
    before = run_benchmark(build, *REFERENCE[1:])
    raw = [(name, kind, run_benchmark(build, binary, pattern))
           for name, binary, pattern, kind in FIGURES]
    after = run_benchmark(build, *REFERENCE[1:])
    reference = {kind: 0.5 * (time_ns(before, kind) + time_ns(after, kind))
                 for kind in ("cpu", "real")}
    figures = {}
    for name, kind, result in raw:
        t = time_ns(result, kind)
        figures[name] = {"benchmark": result["name"], "kind": kind, "time_ns": t,
                         "ratio": t / reference[kind]}
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": f"{platform.node()} ({cpu_model()}, {os.cpu_count()} cores)",
        "reference_ns": reference,
        "reference_spread": time_ns(after, "cpu") / time_ns(before, "cpu"),
        "figures": figures,
    }


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def compare(results, baseline, threshold):
    """Prints each figure's ratio against the baseline; returns the regressed figures."""
    regressed = []
    base = baseline.get("figures", {})
    for name, figure in sorted(results["figures"].items()):
        ratio = figure["ratio"]
        if name not in base:
            print(f"{name}: ratio {ratio:.4g} (no baseline: update it with --update-baseline)")
            continue
        change = ratio / base[name]
        verdict = "REGRESSED" if change > threshold else "ok"
        print(f"{name}: ratio {ratio:.4g}, baseline {base[name]:.4g} ({change:.2f}x) {verdict}")
        if change > threshold:
            regressed.append(name)
    for name in sorted(set(base) - set(results["figures"])):
        print(f"{name}: in the baseline but not measured")
    return regressed


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build", default=str(ROOT / "build"), help="the build directory")
    parser.add_argument("--results", default=str(ROOT / "benchmarks/results/latest.json"))
    parser.add_argument("--baseline", default=str(ROOT / "benchmarks/baseline.json"))
    parser.add_argument("--threshold", type=float, default=2.0,
                        help="a ratio this many times its baseline's fails (default 2)")
    parser.add_argument("--update-baseline", action="store_true",
                        help="write the measured ratios as the baseline")
    parser.add_argument("--compare", metavar="RESULTS",
                        help="compare this results file instead of running the benchmarks")
    args = parser.parse_args()
    if not args.threshold > 1.0:
        print(f"ci.py: --threshold {args.threshold}: must be > 1", file=sys.stderr)
        return 2
    try:
        if args.compare:
            results = json.load(open(args.compare))
        else:
            results = run_figures(args.build)
            pathlib.Path(args.results).parent.mkdir(parents=True, exist_ok=True)
            with open(args.results, "w") as f:
                json.dump(results, f, indent=2)
                f.write("\n")
            print(f"results written to {args.results} (reference {results['reference_ns']['cpu']:.4g}"
                  f" ns CPU; after / before {results['reference_spread']:.3f})")
        if args.update_baseline:
            baseline = {"date": results["date"], "machine": results["machine"],
                        "figures": {n: f["ratio"] for n, f in results["figures"].items()}}
            with open(args.baseline, "w") as f:
                json.dump(baseline, f, indent=2)
                f.write("\n")
            print(f"baseline written to {args.baseline}")
            return 0
        baseline = json.load(open(args.baseline))
    except (OSError, ValueError, KeyError, RuntimeError, subprocess.CalledProcessError) as e:
        print(f"ci.py: {e}", file=sys.stderr)
        return 2
    regressed = compare(results, baseline, args.threshold)
    if regressed:
        print(f"ci.py: {len(regressed)} figure(s) more than {args.threshold:g}x their baseline: "
              f"{', '.join(regressed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
