#!/usr/bin/env python3
"""DM's simulated knee kinematics against its fluoroscopic gait, before and after calibration.

Reads the OpenSim storage file of the fluoroscopy (time = % gait; knee_ant_r in m; the rotation
labels permuted: knee_rot_r = flexion, knee_add_r = internal/external rotation, in rad) and the
channels CSVs that `genu report` writes for runs of data/validation/dm_gait.toml (trial_time_s,
flexion_deg, femur_ap_mm, internal_rotation_deg). On the fluoroscopy's rows inside the window
it maps the data as data/validation/dm_calibration.toml does (AP = 1000 x knee_ant_r mm,
internal rotation = -57.29578 x knee_add_r deg, flexion = -57.29578 x knee_rot_r deg),
interpolates each run linearly at those rows (% gait = trial time / cycle), removes each
series' mean over the rows, and prints the RMS and largest absolute error per target and run;
also the absolute offsets (means) that the comparison removes and the flexion tracking. With
--plot it writes overlay plots (PNG and SVG, gnuplot) and their data file.

  validation/compare_dm_kinematics.py STO --cycle-s 1.1 --window-pct 0 12 \\
      --run before out/dm/before/channels_0.csv --run after out/dm/after/channels_0.csv \\
      --plot docs/validation
"""
import argparse
import bisect
import math
import os
import subprocess
import sys

from compare_knee_forces import read_columns  # the report CSV reader (same folder)

RAD_TO_DEG = 57.29578


def read_sto(path):
    with open(path) as f:
        lines = f.read().splitlines()
    try:
        end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    except StopIteration:
        sys.exit(f"{path}: no endheader line")
    names = lines[end + 1].split()
    rows = [[float(c) for c in l.split()] for l in lines[end + 2:] if l.strip()]
    return {n: [r[j] for r in rows] for j, n in enumerate(names)}


def interpolate(t, y, at):
    if at < t[0] - 1e-9 or at > t[-1] + 1e-9:
        return math.nan
    j = min(max(bisect.bisect_right(t, at) - 1, 0), len(t) - 2)
    w = min(max((at - t[j]) / (t[j + 1] - t[j]), 0.0), 1.0)
    return y[j] + w * (y[j + 1] - y[j])


def centred(v):
    m = sum(v) / len(v)
    return [x - m for x in v], m


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("sto")
    p.add_argument("--cycle-s", type=float, required=True, help="gait cycle duration, s")
    p.add_argument("--window-pct", type=float, nargs=2, required=True,
                   help="first and last %% gait of the comparison")
    p.add_argument("--run", nargs=2, action="append", metavar=("NAME", "CHANNELS_CSV"),
                   required=True)
    p.add_argument("--plot", help="folder for dm_kinematics.{png,svg} and its data")
    a = p.parse_args()

    sto = read_sto(a.sto)
    rows = [i for i, g in enumerate(sto["time"]) if a.window_pct[0] <= g <= a.window_pct[1]]
    gait = [sto["time"][i] for i in rows]
    measured = {
        "femur_ap_mm": [1000.0 * sto["knee_ant_r"][i] for i in rows],
        "internal_rotation_deg": [-RAD_TO_DEG * sto["knee_add_r"][i] for i in rows],
        "flexion_deg": [-RAD_TO_DEG * sto["knee_rot_r"][i] for i in rows],
    }
    units = {"femur_ap_mm": "mm", "internal_rotation_deg": "deg", "flexion_deg": "deg"}
    runs = {}
    for name, path in a.run:
        ch = read_columns(path)
        t = ch["trial_time_s"]
        runs[name] = {k: [interpolate(t, ch[k], g * a.cycle_s / 100.0) for g in gait]
                      for k in measured}
    print(f"{len(rows)} rows, {gait[0]:g}-{gait[-1]:g} % gait; errors after removing each "
          "series' mean over them")
    print("| target | run | RMS error | peak error | mean removed, measured / simulated |")
    print("|---|---|---|---|---|")
    centred_series = {}
    for k in ("femur_ap_mm", "internal_rotation_deg"):
        m, m_mean = centred(measured[k])
        centred_series[(k, "measured")] = m
        for name in runs:
            s, s_mean = centred(runs[name][k])
            centred_series[(k, name)] = s
            e = [x - y for x, y in zip(s, m)]
            rms = math.sqrt(sum(x * x for x in e) / len(e))
            peak = max(abs(x) for x in e)
            print(f"| {k} | {name} | {rms:.3f} {units[k]} | {peak:.3f} {units[k]} | "
                  f"{m_mean:.2f} / {s_mean:.2f} {units[k]} |")
    for name in runs:
        e = [x - y for x, y in zip(runs[name]["flexion_deg"], measured["flexion_deg"])]
        print(f"flexion tracking, {name}: RMS {math.sqrt(sum(x * x for x in e) / len(e)):.3f} "
              f"deg, max {max(abs(x) for x in e):.3f} deg")

    if a.plot:
        os.makedirs(a.plot, exist_ok=True)
        data = os.path.join(a.plot, "dm_kinematics.dat")
        names = list(runs)
        with open(data, "w") as f:
            f.write("# gait_pct measured_ap " + " ".join(f"{n}_ap" for n in names) +
                    " measured_rot " + " ".join(f"{n}_rot" for n in names) +
                    " (deviations from the mean: mm, deg)\n")
            for i, g in enumerate(gait):
                cols = [centred_series[("femur_ap_mm", "measured")][i]]
                cols += [centred_series[("femur_ap_mm", n)][i] for n in names]
                cols += [centred_series[("internal_rotation_deg", "measured")][i]]
                cols += [centred_series[("internal_rotation_deg", n)][i] for n in names]
                f.write(f"{g:g} " + " ".join(f"{c:.5f}" for c in cols) + "\n")
        colours = ["#d62728", "#1f77b4", "#2ca02c"]
        n = len(names)
        for term, ext in (("pngcairo size 1000,450", "png"), ("svg size 1000,450", "svg")):
            ap = ", ".join(f"'{data}' u 1:{3 + j} w lp lw 2 pt 7 ps 0.5 lc rgb '{colours[j % 3]}' "
                           f"t '{names[j]}'" for j in range(n))
            rot = ", ".join(f"'{data}' u 1:{4 + n + j} w lp lw 2 pt 7 ps 0.5 "
                            f"lc rgb '{colours[j % 3]}' t '{names[j]}'" for j in range(n))
            script = f"""
set terminal {term} noenhanced
set output '{os.path.join(a.plot, "dm_kinematics." + ext)}'
set multiplot layout 1,2 title "DM, loading response: fluoroscopy (black) and genu, deviations from the mean"
set xlabel "gait (%)"
set grid
set key top left
set ylabel "femoral AP on the insert (mm, + anterior)"
plot '{data}' u 1:2 w lp lw 2 pt 5 ps 0.6 lc rgb '#000000' t 'fluoroscopy', {ap}
set ylabel "internal rotation of the femur (deg)"
plot '{data}' u 1:{3 + n} w lp lw 2 pt 5 ps 0.6 lc rgb '#000000' t 'fluoroscopy', {rot}
unset multiplot
"""
            subprocess.run(["gnuplot"], input=script, text=True, check=True)
        print(f"plots: {os.path.join(a.plot, 'dm_kinematics.png')} (and .svg)")


if __name__ == "__main__":
    main()
