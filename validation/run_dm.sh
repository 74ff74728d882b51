#!/bin/sh
# Subject DM (6th Grand Challenge, OpenSim JAM model): kinematic calibration against the
# fluoroscopic gait (docs/validation.md, "DM: kinematic calibration against fluoroscopy").
# From the repository root, after building, with the data at ../shared/data:
#   validation/run_dm.sh import     only import DM (out/dm_import/, which dm_gait.toml includes)
#   validation/run_dm.sh compare    import, then the runs before and after the committed
#                                   data/validation/dm_calibrated.toml, the table and the plot
#   validation/run_dm.sh            import, calibrate (3-7 min on one core; writes
#                                   data/validation/dm_calibrated.toml), then compare
set -e
MODE=${1:-all}
DATA=../shared/data
STO="$DATA/gc6-dm/fluoroscopy/Fluoroscopic Gait Data.sto"
OUT=out/dm
mkdir -p "$OUT"
build/genu import-osim "$DATA/gc6-dm/DM.osim" -o out/dm_import > "$OUT/import.log" 2>&1
[ "$MODE" = import ] && exit 0
if [ "$MODE" = all ]; then
  build/genu calibrate data/validation/dm_calibration.toml -o "$OUT/dm_calib.h5" --threads 1 -q
  cp "$OUT/dm_calib.toml" data/validation/dm_calibrated.toml
fi
build/genu simulate data/validation/dm_gait.toml -o "$OUT/before.h5" > "$OUT/before.log" || true
build/genu simulate data/validation/dm_gait.toml data/validation/dm_calibrated.toml \
  -o "$OUT/after.h5" > "$OUT/after.log" || true
head -1 "$OUT/before.log" "$OUT/after.log"
for run in before after; do
  build/genu report "$OUT/$run.h5" -o "$OUT/${run}_report" > /dev/null
done
python3 validation/compare_dm_kinematics.py "$STO" --cycle-s 1.1 --window-pct 0 12 \
  --run before "$OUT/before_report/channels_0.csv" \
  --run after "$OUT/after_report/channels_0.csv" --plot "$OUT/plot"
cp "$OUT/plot/dm_kinematics.png" "$OUT/plot/dm_kinematics.svg" docs/validation/
