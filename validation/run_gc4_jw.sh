#!/bin/sh
# Runs the two Grand Challenge calibration trials of subject JW that genu drives by measured
# motion, and compares the predicted tibiofemoral force with the measured one
# (docs/validation.md). From the repository root, after building: validation/run_gc4_jw.sh
# Writes out/validation/: the result files, their reports, and the overlay plots.
set -e
DATA=${GENU_SHARED_DATA:-../shared/data}
OUT=out/validation
BW=654.327  # 66.7 kg x 9.81 m/s^2, the subject's body weight as genu computes it
mkdir -p "$OUT"
for trial in 2legsquat1 ngait_og3; do
  build/genu simulate "examples/gc4_jw_$trial.toml" -o "$OUT/$trial.h5" --set solver.output_interval_s=0.005 || true
  build/genu report "$OUT/$trial.h5" -o "$OUT/${trial}_report" > /dev/null
  python3 validation/compare_knee_forces.py "$OUT/${trial}_report/channels_0.csv" \
    "$DATA/gc4-jw/trials/$trial/knee_forces.csv" --body-weight-n $BW --name "$trial" --plot "$OUT"
done
