#!/usr/bin/python3
"""The CI benchmark step's comparison (benchmarks/ci.py --compare), on results files made here:
a figure 3x its baseline's ratio fails naming it, 1.5x passes, a figure without a baseline only
warns, a missing file is exit 2, and --update-baseline writes the ratios it read."""

import json
import pathlib
import subprocess
import sys
import tempfile

CI = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "ci.py"


def results(ratios):
    return {"date": "2026-12-18T00:00:00+00:00", "machine": "test", "reference_ns":
            {"cpu": 1e6, "real": 1e6}, "reference_spread": 1.0,
            "figures": {n: {"benchmark": n, "kind": "cpu", "time_ns": r * 1e6, "ratio": r}
                        for n, r in ratios.items()}}


def run(directory, ratios, baseline, *extra):
    d = pathlib.Path(directory)
    (d / "latest.json").write_text(json.dumps(results(ratios)))
    (d / "baseline.json").write_text(json.dumps({"figures": baseline}))
    p = subprocess.run([sys.executable, str(CI), "--compare", str(d / "latest.json"),
                        "--baseline", str(d / "baseline.json"), *extra],
                       capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


def main():
    failures = []
    checks = [0]

    def check(condition, what, output):
        checks[0] += 1
        if not condition:
            failures.append(f"{what}\n{output}")

    baseline = {"contact_kernel": 0.5, "short_bend": 400.0}
    with tempfile.TemporaryDirectory() as d:
        code, out = run(d, {"contact_kernel": 1.5, "short_bend": 400.0}, baseline)
        check(code == 1, "a 3x regression must exit 1", out)
        check("contact_kernel: ratio 1.5, baseline 0.5 (3.00x) REGRESSED" in out,
              "the regression is named with its ratios", out)
        check("short_bend: ratio 400, baseline 400 (1.00x) ok" in out, "the other is ok", out)

        code, out = run(d, {"contact_kernel": 0.75, "short_bend": 300.0}, baseline)
        check(code == 0, "1.5x (within 2x) must pass", out)

        code, out = run(d, {"contact_kernel": 0.5, "short_bend": 400.0, "new": 1.0}, baseline)
        check(code == 0 and "new: ratio 1 (no baseline" in out,
              "a figure without a baseline warns and passes", out)

        code, out = run(d, {"contact_kernel": 1.5}, baseline, "--threshold", "4")
        check(code == 0 and "short_bend: in the baseline but not measured" in out,
              "--threshold 4 passes 3x and names the figure not measured", out)

        code, out = run(d, {"contact_kernel": 0.9}, baseline, "--update-baseline")
        written = json.loads((pathlib.Path(d) / "baseline.json").read_text())
        check(code == 0 and written["figures"] == {"contact_kernel": 0.9},
              "--update-baseline writes the ratios read", out)

        p = subprocess.run([sys.executable, str(CI), "--compare", str(pathlib.Path(d) / "none"),
                            "--baseline", str(pathlib.Path(d) / "baseline.json")],
                           capture_output=True, text=True)
        check(p.returncode == 2 and "none" in p.stderr, "a missing results file is exit 2",
              p.stdout + p.stderr)
    for f in failures:
        print("FAILED:", f)
    print(f"{checks[0] - len(failures)} of {checks[0]} checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
