#!/usr/bin/env python3
"""Predicted tibiofemoral force of one measured-motion run, without measured data.

Reads the channels CSV that `genu report` writes (trial_time_s, activity_pct,
tf_total_force_N, tf_medial_force_N, tf_lateral_force_N), prints one table row per force
(total, medial, lateral) with its peak in newtons and body weights, the trial time and
activity % of the peak and the mean over the window, and writes the curves, in newtons and
body weights, to OUT_DIR/<name>_tf_prediction.csv. --header prints the table's header first.

  validation/predicted_knee_forces.py CHANNELS_CSV --body-weight-n 654.3 --name stairupf1 \
      --out out/validation/predictions
"""
import argparse
import csv
import os
import sys

FORCES = [("total", "tf_total_force_N"), ("medial", "tf_medial_force_N"),
          ("lateral", "tf_lateral_force_N")]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("channels")
    p.add_argument("--body-weight-n", type=float, required=True)
    p.add_argument("--name", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--header", action="store_true")
    args = p.parse_args()
    with open(args.channels, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{args.channels}: no data rows")
    col = {k: [float(r[k]) for r in rows] for k in rows[0]}
    bw = args.body_weight_n
    t, pct = col["trial_time_s"], col["activity_pct"]
    if args.header:
        print("| trial | simulated (s) | reached (%) | force | peak (N) | peak (BW) | at (s) "
              "| at (%) | mean (BW) |")
        print("|---|---|---|---|---|---|---|---|---|")
    window = f"{t[0]:.2f}-{t[-1]:.2f}"
    for i, (label, channel) in enumerate(FORCES):
        y = col[channel]
        k = max(range(len(y)), key=lambda j: y[j])
        first = i == 0
        print(f"| {args.name if first else ''} | {window if first else ''} | "
              f"{pct[-1]:.0f} | {label} | {y[k]:.0f} | {y[k] / bw:.2f} | {t[k]:.3f} | "
              f"{pct[k]:.0f} | {sum(y) / len(y) / bw:.2f} |")
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, f"{args.name}_tf_prediction.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["trial_time_s", "activity_pct"] +
                   [c for _, c in FORCES] + [c.replace("_N", "_BW") for _, c in FORCES])
        for j in range(len(t)):
            w.writerow([f"{t[j]:.4f}", f"{pct[j]:.2f}"] +
                       [f"{col[c][j]:.2f}" for _, c in FORCES] +
                       [f"{col[c][j] / bw:.4f}" for _, c in FORCES])


if __name__ == "__main__":
    main()
