#!/bin/sh
# Runs the reference cases of a refactoring with one genu binary, to compare two builds bit for
# bit (validation/compare_results.py): the default deep knee bend, the example sweep, JW's two
# calibration trials and DM's gait. From the repository root:
#   validation/bit_identity.sh OLD_GENU out/identity/before
#   validation/bit_identity.sh build/genu out/identity/after
#   python3 validation/compare_results.py out/identity/before out/identity/after
# A case that exits non-zero (a guard ending a run) still leaves its result file; the
# comparison covers it as it is.
set -e
GENU=$1
OUT=$2
[ -n "$GENU" ] && [ -n "$OUT" ] || { echo "usage: $0 GENU OUTDIR" >&2; exit 2; }
mkdir -p "$OUT"
rm -f "$OUT"/*.h5 "$OUT"/*.h5.journal
"$GENU" simulate -o "$OUT/dkb.h5" > "$OUT/dkb.log" 2>&1 || true
"$GENU" sweep data/sweeps/pcr_placement.toml -o "$OUT/sweep.h5" --threads 2 > "$OUT/sweep.log" 2>&1 || true
for run in jw_2legsquat1 jw_ngait_og3; do
  "$GENU" simulate "data/validation/$run.toml" -o "$OUT/$run.h5" > "$OUT/$run.log" 2>&1 || true
done
# DM: imported by this binary (out/dm_import/, which dm_gait.toml includes), then its gait with
# the calibrated values.
DATA=${GENU_SHARED_DATA:-../shared/data}
"$GENU" import-osim "$DATA/gc6-dm/DM.osim" -o out/dm_import > "$OUT/dm_import.log" 2>&1
"$GENU" simulate data/validation/dm_gait.toml data/validation/dm_calibrated.toml \
  -o "$OUT/dm_gait.h5" > "$OUT/dm_gait.log" 2>&1 || true
ls "$OUT"/*.h5
