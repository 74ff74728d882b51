#!/bin/sh
# Predicts the tibiofemoral forces of subject JW's validation-only trials (4th Grand Challenge:
# the trials the data's README marks "validation only", whose forces are not in the data) with
# the calibrated subject: data/validation/jw_<trial>.toml, each including jw_subject.toml and
# jw_calibrated.toml (docs/validation.md, "Predictions"). From the repository root, after
# building:
#   validation/run_jw_predictions.sh
# Writes out/validation/predictions/: result files, reports, each trial's predicted total,
# medial and lateral force curve (<trial>_tf_prediction.csv) and the table it prints
# (predictions.md). A run that does not complete is reported and the others go on.
set -e
OUT=out/validation/predictions
BW=654.327  # 66.7 kg x 9.81 m/s^2, the subject's body weight as genu computes it
mkdir -p "$OUT"
header=--header
completed=""
: > "$OUT/predictions.md"
for trial in chairrise1 stairupf1 ngait_og5 ngait_tm_fast1 mtpgait3 bouncy7; do
  status=0
  build/genu simulate "data/validation/jw_$trial.toml" -o "$OUT/$trial.h5" \
    --set solver.output_interval_s=0.005 > "$OUT/$trial.log" 2>&1 || status=$?
  if [ "$status" -ne 0 ]; then
    echo "$trial: genu simulate exited $status ($(head -n 1 "$OUT/$trial.log"))" >&2
  else
    completed="$completed $trial"
  fi
  if [ -f "$OUT/$trial.h5" ] && build/genu report "$OUT/$trial.h5" -o "$OUT/${trial}_report" \
      > /dev/null 2>&1; then
    python3 validation/predicted_knee_forces.py "$OUT/${trial}_report/channels_0.csv" \
      --body-weight-n $BW --name "$trial" --out "$OUT" $header | tee -a "$OUT/predictions.md"
    header=
  fi
done
# The completed runs' predicted totals over activity % in one plot (gnuplot).
plot=""
for trial in $completed; do
  f="$OUT/${trial}_tf_prediction.csv"
  [ -f "$f" ] && plot="$plot${plot:+, }'$f' u 2:6 w l lw 2 t '$trial'"
done
if [ -n "$plot" ]; then
  for fmt in "pngcairo size 900,600:png" "svg size 900,600:svg"; do
    gnuplot <<EOF
set terminal ${fmt%%:*} noenhanced
set output '$OUT/predictions_tf_total.${fmt##*:}'
set title "JW, validation-only trials: predicted total tibiofemoral force"
set xlabel "activity (%)"
set ylabel "force (BW)"
set datafile separator ","
set key outside right
set grid
plot $plot
EOF
  done
fi
