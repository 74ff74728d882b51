#!/usr/bin/env python3
"""Predicted against measured tibiofemoral force for one measured-motion run.

Reads the channels CSV that `genu report` writes (trial_time_s, flexion_deg,
flexion_desired_deg, tf_total_force_N, tf_medial_force_N, tf_lateral_force_N), and a Grand Challenge knee_forces.csv (total_N,
medial_N, lateral_N on the same clock), interpolates the measurement linearly at the
simulated samples, and prints the RMS error, the peak error (predicted peak minus measured
peak) and the largest instantaneous error of the total, medial and lateral force, in body
weights, and how closely the simulated knee flexion tracked the measured one. With --plot it writes an overlay plot (PNG and SVG, gnuplot) and its data file.

  validation/compare_knee_forces.py CHANNELS_CSV KNEE_FORCES_CSV --body-weight-n 654.3 \
      --name 2legsquat1 --plot out/validation
"""
import argparse
import bisect
import csv
import math
import os
import subprocess
import sys


def read_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{path}: no data rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def interpolate(t, y, at):
    out = []
    for x in at:
        i = bisect.bisect_right(t, x)
        if i == 0 or i == len(t):
            sys.exit(f"time {x} s lies outside the measurement [{t[0]}, {t[-1]}] s")
        w = (x - t[i - 1]) / (t[i] - t[i - 1])
        out.append(y[i - 1] + w * (y[i] - y[i - 1]))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("channels_csv")
    p.add_argument("knee_forces_csv")
    p.add_argument("--body-weight-n", type=float, required=True)
    p.add_argument("--name", default="run")
    p.add_argument("--plot", metavar="DIR")
    a = p.parse_args()

    sim = read_columns(a.channels_csv)
    meas = read_columns(a.knee_forces_csv)
    t = sim["trial_time_s"]
    bw = a.body_weight_n
    pairs = [("total", "tf_total_force_N", "total_N"),
             ("medial", "tf_medial_force_N", "medial_N"),
             ("lateral", "tf_lateral_force_N", "lateral_N")]
    print(f"{a.name}: {len(t)} samples, trial time {t[0]:.3f}-{t[-1]:.3f} s, BW {bw:.1f} N")
    track = [x - y for x, y in zip(sim["flexion_deg"], sim["flexion_desired_deg"])]
    print(f"flexion tracking: RMS {math.sqrt(sum(e * e for e in track) / len(track)):.2f} deg, "
          f"max {max(abs(e) for e in track):.2f} deg")
    print(f"{'force':8} {'RMS error':>10} {'peak pred':>10} {'peak meas':>10} "
          f"{'peak err':>9} {'max |err|':>10}   (BW)")
    series = {}
    for label, sim_key, meas_key in pairs:
        pred = [v / bw for v in sim[sim_key]]
        ref = [v / bw for v in interpolate(meas["time_s"], meas[meas_key], t)]
        err = [x - y for x, y in zip(pred, ref)]
        rms = math.sqrt(sum(e * e for e in err) / len(err))
        print(f"{label:8} {rms:10.2f} {max(pred):10.2f} {max(ref):10.2f} "
              f"{max(pred) - max(ref):9.2f} {max(abs(e) for e in err):10.2f}")
        series[label] = (pred, ref)

    if a.plot:
        os.makedirs(a.plot, exist_ok=True)
        data = os.path.join(a.plot, f"{a.name}_tf_forces.dat")
        with open(data, "w") as f:
            f.write("# trial_time_s pred_total meas_total pred_medial meas_medial "
                    "pred_lateral meas_lateral (BW)\n")
            for i, x in enumerate(t):
                f.write(f"{x:.5f}" + "".join(
                    f" {series[k][0][i]:.5f} {series[k][1][i]:.5f}"
                    for k in ("total", "medial", "lateral")) + "\n")
        for term, ext in (("pngcairo size 900,600", "png"), ("svg size 900,600", "svg")):
            script = f"""
set terminal {term} noenhanced
set output '{os.path.join(a.plot, a.name + "_tf_forces." + ext)}'
set title "{a.name}: tibiofemoral force, predicted (lines) and measured (points)"
set xlabel "trial time (s)"
set ylabel "force (BW)"
set key outside right
set grid
plot '{data}' u 1:2 w l lw 2 lc rgb '#000000' t 'total, predicted', \\
     '{data}' u 1:3 w p pt 7 ps 0.4 lc rgb '#000000' t 'total, measured', \\
     '{data}' u 1:4 w l lw 2 lc rgb '#1f77b4' t 'medial, predicted', \\
     '{data}' u 1:5 w p pt 7 ps 0.4 lc rgb '#1f77b4' t 'medial, measured', \\
     '{data}' u 1:6 w l lw 2 lc rgb '#d62728' t 'lateral, predicted', \\
     '{data}' u 1:7 w p pt 7 ps 0.4 lc rgb '#d62728' t 'lateral, measured'
"""
            subprocess.run(["gnuplot"], input=script, text=True, check=True)
        print(f"plots: {os.path.join(a.plot, a.name + '_tf_forces.png')} (and .svg)")


if __name__ == "__main__":
    main()
