#!/usr/bin/env bash
# The full-conveyor transient fits of docs/reduced-model.md ("Full-conveyor transients"): the base card
# models/reduced/study_full_base.toml refitted on the 100 and 140 r/min DEM start-ups
# (models/reduced/truth/full_conveyor/), then compared, unchanged, with the held-out 60 and 120 r/min start-ups.
# Cards: A (intake time constant in seconds, beta = 0), B (intake per revolution, beta = 1), C (B + fill slope).
#
# Usage: validation/reduced_model/fit_full_conveyor.sh AUGER_EXE [WORK_DIR]   (seconds; writes cards in WORK_DIR)
set -euo pipefail
AUGER=$(readlink -f "${1:?usage: fit_full_conveyor.sh AUGER_EXE [WORK_DIR]}")
WORK=${2:-${TMPDIR:-/tmp}/auger_fit_full_conveyor}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
TRUTH="$ROOT/models/reduced/truth/full_conveyor"
mkdir -p "$WORK"
base="$ROOT/models/reduced/study_full_base.toml"
sed 's/^intake_speed_exponent = 0.0 /intake_speed_exponent = 1.0 /' "$base" > "$WORK/base_beta1.toml"
fit() {  # NAME BASE_CARD PARAMETERS
  "$AUGER" reduced dem-transient "$2" "$TRUTH/startup_100rpm" "$TRUTH/startup_140rpm" --fit "$3" \
    --out-card "$WORK/$1.toml" --out "$WORK/$1_fit.txt"
  "$AUGER" reduced dem-transient "$WORK/$1.toml" "$TRUTH/startup_60rpm" "$TRUTH/startup_120rpm" \
    --out "$WORK/$1_held_out.txt" --chart "$WORK/$1_held_out.png"
  echo "== card $1 (fitted on 100 + 140 r/min)"; cat "$WORK/$1_fit.txt"
  echo "== card $1 on the held-out 60 and 120 r/min start-ups"; cat "$WORK/$1_held_out.txt"
}
fit A "$base" volumetric_efficiency,max_fill,intake_time_constant_s
fit B "$WORK/base_beta1.toml" volumetric_efficiency,max_fill,intake_time_constant_s
fit C "$WORK/base_beta1.toml" volumetric_efficiency,fill_efficiency_slope,max_fill,intake_time_constant_s
