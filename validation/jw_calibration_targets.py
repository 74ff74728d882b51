#!/usr/bin/env python3
"""Calibration targets of subject JW from the calibration trials' knee_forces.csv.

`genu calibrate` compares channels over activity % (docs/calibration.md); the Grand Challenge
forces are on the trial's clock. For each calibration trial this reads the window
(activity.start_s, activity.end_s) from data/validation/jw_<trial>.toml, interpolates the
measured total, medial and lateral tibiofemoral forces (total_N, medial_N, lateral_N)
linearly at every 1 % of that window, and writes OUT_DIR/<trial>_tf.csv with the columns
activity_pct, total_N, medial_N, lateral_N, which data/validation/jw_calibration.toml names.
The data are read where they lie (../shared/data or $GENU_SHARED_DATA); the written files are
run outputs, not repository files. Only the calibration trials have forces.

  validation/jw_calibration_targets.py [--out out/validation/jw_calibration]
"""
import argparse
import bisect
import csv
import os
import sys
import tomllib

TRIALS = ["2legsquat1", "ngait_og3"]  # the data's calibration trials (shared/data/README.md)


def interpolate(xs, ys, x):
    i = bisect.bisect_left(xs, x)
    if i == 0 or i == len(xs):
        sys.exit(f"{x} s lies outside the measured forces ({xs[0]}-{xs[-1]} s)")
    w = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
    return ys[i - 1] + w * (ys[i] - ys[i - 1])


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out/validation/jw_calibration")
    p.add_argument("--data", default=os.environ.get("GENU_SHARED_DATA", "../shared/data"))
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for trial in TRIALS:
        with open(f"data/validation/jw_{trial}.toml", "rb") as f:
            activity = tomllib.load(f)["activity"]
        start, end = activity["start_s"], activity["end_s"]
        source = os.path.join(args.data, "gc4-jw", "trials", trial, "knee_forces.csv")
        with open(source, newline="") as f:
            rows = list(csv.DictReader(f))
        t = [float(r["time_s"]) for r in rows]
        columns = ["total_N", "medial_N", "lateral_N"]
        series = {c: [float(r[c]) for r in rows] for c in columns}
        path = os.path.join(args.out, f"{trial}_tf.csv")
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["activity_pct"] + columns)
            for pct in range(101):
                x = start + (end - start) * pct / 100.0
                w.writerow([pct] + [f"{interpolate(t, series[c], x):.3f}" for c in columns])
        print(f"{path}: {source} over {start}-{end} s at every 1 %")


if __name__ == "__main__":
    main()
