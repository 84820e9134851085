#!/usr/bin/env bash
# The main job's reduced-model card, models/reduced/wheat_flour_full.toml: the compartment model of the hopper-fed
# full conveyor models/cases/study_full.toml (0.3 m screw, 0.1 m feed section, 4 cells per pitch), in two steps:
#  1. its dynamics (feed-cell fill max_fill, intake time constant, transport efficiency at one contact point) from
#     the DEM start-ups from empty at 100 and 140 r/min: card A of fit_full_conveyor.sh;
#  2. its transport efficiency as a closure over speed and the seven contact parameters, fitted on the steady flows
#     of the full-conveyor truth table models/reduced/truth/full_conveyor_contact.csv (make_truth_full_contact.sh),
#     card A's dynamics held; terms the data do not identify are dropped (below).
# Held out of step 2, chosen before the fit: design points c3 and c5 and the start-ups at 60 and 120 r/min (rows
# 12, 14, 15, 17 of the truth table); their errors are written into the card.
#
# Usage: validation/reduced_model/make_wheat_flour_full_card.sh AUGER_EXE [WORK_DIR]
# Environment: FLOW_SD (kg/s, default 0.01: the full-conveyor runs' batch-means standard error), CLOSURE_TERMS.
set -euo pipefail
AUGER=$(readlink -f "${1:?usage: make_wheat_flour_full_card.sh AUGER_EXE [WORK_DIR]}")
WORK=$(realpath -m "${2:-${TMPDIR:-/tmp}/auger_wheat_flour_full_card}")
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
cd "$ROOT"
mkdir -p "$WORK"
validation/reduced_model/fit_full_conveyor.sh "$AUGER" "$WORK/dynamics" > "$WORK/dynamics.txt"
TRUTH=models/reduced/truth/full_conveyor_contact.csv
CARD=models/reduced/wheat_flour_full.toml
# Step 2's closure starts from linear terms in speed and the seven contact parameters and the square of the wall
# friction (10 coefficients on 14 fitted rows), then drops, one at a time, the term whose 95 % interval includes
# zero with the smallest |estimate / standard error| (hierarchy kept: mu_pw stays while mu_pw^2 does), refitting
# each time, until every term is identified. CLOSURE_TERMS overrides the starting terms.
# Every campaign factor stays a card input; a dropped term's contact is an input without a term (--inputs).
ALL_CONTACTS=restitution_pp,friction_pp,rolling_friction_pp,restitution_pw,friction_pw,rolling_friction_pw,surface_energy_pp_j_m2
TERMS=${CLOSURE_TERMS:-speed,restitution_pp,friction_pp,rolling_friction_pp,restitution_pw,friction_pw,rolling_friction_pw,surface_energy_pp_j_m2,friction_pw^2}
commit=$(git rev-parse HEAD 2>/dev/null || echo unknown)
version=$("$AUGER" --version 2>/dev/null | head -1 || echo unknown)
case_hash=$(cat models/cases/study_full.toml models/materials/wheat_flour_cg3mm.toml | sha256sum | cut -c1-16)
while :; do
  closure="volumetric_efficiency:${TERMS/speed,/speed:}"
  [[ $TERMS == speed,* ]] || closure="volumetric_efficiency::$TERMS"
  inputs=$(python3 -c "import sys; t=sys.argv[1].split(','); print(','.join(c for c in sys.argv[2].split(',') if c not in t))" "$TERMS" "$ALL_CONTACTS")
  "$AUGER" reduced fit "$TRUTH" --base "$WORK/dynamics/A.toml" --out "$CARD" --closure "$closure" --observe flow \
    ${inputs:+--inputs "$inputs"} \
    --flow-sd "${FLOW_SD:-0.01}" --hold-out 12,14,15,17 \
    --provenance "code_commit=$commit" --provenance "code_version=$version" \
    --provenance "dem_cases=study_full+wheat_flour_cg3mm=$case_hash with the --set overrides of validation/reduced_model/full_conveyor_contact_design.csv (particles.density_kg_m3=1043.96); dynamics from models/reduced/truth/full_conveyor/startup_100rpm and startup_140rpm (fit_full_conveyor.sh card A)" \
    --provenance "date=$(date -u +%F)" \
    --chart "${CARD%.toml}_mass_flow.png" --parity-chart "${CARD%.toml}_parity.png" --format json > "$WORK/fit.json"
  drop=$(python3 - "$WORK/fit.json" "$TERMS" <<'PY'
import json, sys
fit = json.load(open(sys.argv[1]))
terms = sys.argv[2].split(",")
weak = []
for c in fit["coefficients"]:
    term = c["name"].split(".", 1)[1]
    if term == "base" or c["ci"][0] > 0 or c["ci"][1] < 0:
        continue
    if term == "friction_pw" and "friction_pw^2" in terms:
        continue  # hierarchy
    weak.append((abs(c["estimate"] / c["std_error"]), term))
print(min(weak)[1] if weak else "")
PY
)
  [ -z "$drop" ] && break
  echo "make_wheat_flour_full_card: dropping $drop (its interval includes zero)" >&2
  TERMS=$(echo ",$TERMS," | sed "s/,${drop//^/\\^},/,/; s/^,//; s/,$//")
done
echo "wrote $CARD, closure terms $TERMS (fit report: $WORK/fit.json)" >&2
