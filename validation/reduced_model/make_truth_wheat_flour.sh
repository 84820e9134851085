#!/usr/bin/env bash
# DEM truth of the wheat-flour reduced-model card (issues #5/#6): runs the design of wheat_flour_design.csv
# (written by wheat_flour_design.py, stage by stage; the held-out points (role holdout) are chosen before any fit of
# their stage) on the flood-fed
# periodic slice models/cases/study_flood_slice.toml with `auger dem run CASE --set KEY=VALUE ...`, concatenates
# the run records into models/reduced/truth/wheat_flour_flood_slice.csv (design order) and fits
# models/reduced/wheat_flour_dem.toml with the held-out rows kept out of the fit.
#
# Usage: validation/reduced_model/make_truth_wheat_flour.sh AUGER_EXE [WORK_DIR]
# Environment: PARTICLE_DENSITY (kg/m^3, default 1046.0: `auger dem density models/cases/study_flood_slice.toml
#   --target 500.13`, the value auger study's bulk-density step finds and every DEM run of the study uses; default
#   1043.9582769904202, the value of the committed truth table),
#   DURATION_S (default: the design's duration_s column, empty = the case card's), RUNS (only the first RUNS design
#   rows, default all), JOBS (concurrent single-thread DEM processes, default 1), NICE (niceness of the DEM runs,
#   default 10), REUSE_TRUTH (default 1: a run whose record is already a row of the committed truth table, same rpm
#   and same --set overrides, is taken from it instead of rerun; 0 reruns every row from scratch; REUSE_FROM names
#   another table to take them from), FIT (default 1; 0 stops after writing the truth table),
#   FIT_AUGER (executable for the fit, default AUGER_EXE), CLOSURE (the --closure of the fit), FLOW_SD (kg/s, 0.003), CODE_COMMIT / CODE_VERSION (recorded in the card).
# Runs already done (WORK_DIR/runs/NAME/run.csv) are reused; a log goes to WORK_DIR/make_truth.log.
set -euo pipefail
AUGER=$(readlink -f "${1:?usage: make_truth_wheat_flour.sh AUGER_EXE [WORK_DIR]}")
WORK=${2:-${TMPDIR:-/tmp}/auger_truth_wheat}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
DESIGN="$ROOT/validation/reduced_model/wheat_flour_design.csv"
CASE="$ROOT/models/cases/study_flood_slice.toml"
MATERIAL="$ROOT/models/materials/wheat_flour_cg3mm.toml"
PARTICLE_DENSITY=${PARTICLE_DENSITY:-1043.9582769904202}
JOBS=${JOBS:-1}
NICE=${NICE:-10}
TRUTH=${TRUTH:-$ROOT/models/reduced/truth/wheat_flour_flood_slice.csv}
CARD=${CARD:-$ROOT/models/reduced/wheat_flour_dem.toml}
mkdir -p "$WORK/runs"
LOG="$WORK/make_truth.log"
log() { echo "$(date -u +%FT%TZ) $*" | tee -a "$LOG" >&2; }

# one_run NAME RPM SEED DURATION KEY=VALUE... (DURATION "-": the case card's): one DEM run (skipped when its record exists). At most JOBS DEM processes of
# this executable run on the machine at once (counted with pgrep, so a second invocation of the script shares the
# slots; the machine is shared), and a run another invocation is making is waited for, not started twice.
one_run() {
  local name=$1 rpm=$2 seed=$3 duration=$4; shift 4
  local dir="$WORK/runs/$name"
  while pgrep -f -- "--out $dir --format" > /dev/null; do sleep 10; done
  if [ -s "$dir/run.csv" ]; then log "reuse $name"; return 0; fi
  local sets=(--set "particles.density_kg_m3=$PARTICLE_DENSITY" --set "run.seed=$seed")
  if [ -n "${DURATION_S:-}" ]; then sets+=(--set "run.duration_s=$DURATION_S")
  elif [ "$duration" != "-" ]; then sets+=(--set "run.duration_s=$duration"); fi
  for kv in "$@"; do sets+=(--set "$kv"); done
  local pid
  exec 9> "$WORK/slot.lock"
  while :; do
    flock 9
    if [ "$(pgrep -c -f "^$AUGER dem run" || true)" -lt "$JOBS" ]; then
      log "run $name ($rpm r/min, seed $seed, $*)"
      rm -rf "$dir"
      OMP_NUM_THREADS=1 nice -n "$NICE" /usr/bin/time -f "$name cpu_user_s %U cpu_sys_s %S wall_s %e" -a -o "$WORK/times.txt" \
        "$AUGER" dem run "$CASE" --rpm "$rpm" "${sets[@]}" --out "$dir" --format json > "$WORK/runs/$name.json" 2>> "$WORK/runs/$name.err" &
      pid=$!
      sleep 3
      flock -u 9
      break
    fi
    flock -u 9
    sleep 10
  done
  wait "$pid"
  log "done $name"
}
export -f one_run log
export WORK LOG AUGER CASE PARTICLE_DENSITY DURATION_S JOBS NICE

# the design rows as "name role rpm seed duration key=value ..." lines
mapfile -t specs < <(python3 - "$DESIGN" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for r in rows:
    keys = [k for k in r if "." in k]
    print(" ".join([r["run"], r["role"], r["rpm"], r["seed"], r.get("duration_s") or "-"]
                   + ["%s=%s" % (k, r[k]) for k in keys]))
PY
)
# RUNS=N: only the first N design rows (the design is in priority order; the rest are extra fitted points)
[ -n "${RUNS:-}" ] && specs=("${specs[@]:0:$RUNS}")

# REUSE_TRUTH=1: records already in the committed truth table (matched by rpm and the exact --set overrides string
# the run would get) become WORK/runs/NAME/run.csv, so extending the design runs only the new rows.
REUSE_FROM=${REUSE_FROM:-$TRUTH}
if [ "${REUSE_TRUTH:-1}" = 1 ] && [ -s "$REUSE_FROM" ]; then
  printf '%s\n' "${specs[@]}" | python3 -c '
import csv, io, os, sys
truth, runs, density, duration_all = sys.argv[1:5]
lines = open(truth).read().splitlines()
header, records = lines[0], lines[1:]
by_key = {}
for line, row in zip(records, csv.DictReader(io.StringIO("\n".join(lines)))):
    by_key[(float(row["rpm"]), row["overrides"])] = line
for spec in sys.stdin.read().split("\n"):
    if not spec.strip():
        continue
    name, _role, rpm, seed, duration, *sets = spec.split()
    overrides = ["particles.density_kg_m3=" + density, "run.seed=" + seed]
    if duration_all:
        overrides.append("run.duration_s=" + duration_all)
    elif duration != "-":
        overrides.append("run.duration_s=" + duration)
    key = (float(rpm), ";".join(overrides + sets))
    target = os.path.join(runs, name, "run.csv")
    if key in by_key and not os.path.exists(target):
        os.makedirs(os.path.dirname(target), exist_ok=True)
        with open(target, "w") as f:
            f.write(header + "\n" + by_key[key] + "\n")
        print("reused from the truth table:", name, file=sys.stderr)
' "$REUSE_FROM" "$WORK/runs" "$PARTICLE_DENSITY" "${DURATION_S:-}"
fi
printf '%s\n' "${specs[@]}" | cut -d' ' -f1,3- | xargs -P "$JOBS" -L 1 bash -c 'one_run "$@"' _

# Truth table: the run records in design order, header once.
mkdir -p "$(dirname "$TRUTH")"
first=1 hashes="" hold="" n=0
case_hash=$(cat "$CASE" "$MATERIAL" | sha256sum | cut -c1-16)
for spec in "${specs[@]}"; do
  read -r name role _ <<<"$spec"
  n=$((n + 1))
  f="$WORK/runs/$name/run.csv"
  [ -s "$f" ] || { log "missing $f"; exit 1; }
  if [ $first = 1 ]; then cat "$f"; first=0; else tail -n +2 "$f"; fi
  if [ "$role" = holdout ]; then hold+="${hold:+,}$n"; fi
done > "$TRUTH.tmp"
mv "$TRUTH.tmp" "$TRUTH"
log "truth table $TRUTH: $(( $(wc -l < "$TRUTH") - 1 )) runs; held out rows $hold"
[ "${FIT:-1}" = 1 ] || exit 0

commit=${CODE_COMMIT:-$(git -C "$ROOT" rev-parse HEAD 2>/dev/null || echo unknown)}
version=${CODE_VERSION:-$("$AUGER" --version 2>/dev/null | head -1 || echo unknown)}
FIT_AUGER=$(readlink -f "${FIT_AUGER:-$AUGER}")
# The efficiency closure, fixed in wheat_flour_design.py before the stage-3 runs: affine in speed and the seven
# contact parameters, the square and the cube of the wall friction mu_pw (five levels of it in the fit rows), mu_pw
# times each of the six other factors, the three two-factor interactions among mu_r,pw, mu_pp and gamma, and
# speed x mu_pw (21 coefficients). Stage 2's closure (no speed, no cube, no mu_pw x e_pp / mu_r,pp / e_pw) is in
# git history (41ab940). CLOSURE overrides it.
CLOSURE=${CLOSURE:-volumetric_efficiency:speed:restitution_pp,friction_pp,rolling_friction_pp,restitution_pw,friction_pw,rolling_friction_pw,surface_energy_pp_j_m2,friction_pw^2,friction_pw^3,friction_pw*restitution_pp,friction_pw*friction_pp,friction_pw*rolling_friction_pp,friction_pw*restitution_pw,friction_pw*rolling_friction_pw,friction_pw*surface_energy_pp_j_m2,rolling_friction_pw*friction_pp,rolling_friction_pw*surface_energy_pp_j_m2,friction_pp*surface_energy_pp_j_m2,speed*friction_pw}
# The card records the truth table's path relative to the repository (no machine path in a tracked card).
CARD=$(realpath -m "$CARD"); WORK=$(realpath -m "$WORK")
truth_rel=$(realpath -m --relative-to="$ROOT" "$TRUTH")
cd "$ROOT"
"$FIT_AUGER" reduced fit "$truth_rel" --base "$ROOT/models/reduced/wheat_flour_flood_base.toml" --out "$CARD" \
  --closure "$CLOSURE" --observe flow --flow-sd "${FLOW_SD:-0.003}" --hold-out "$hold" \
  --provenance "code_commit=$commit" --provenance "code_version=$version" \
  --provenance "dem_cases=study_flood_slice+wheat_flour_cg3mm=$case_hash with the --set overrides of validation/reduced_model/wheat_flour_design.csv (particles.density_kg_m3=$PARTICLE_DENSITY)" \
  --provenance "date=$(date -u +%F)" \
  --chart "${CARD%.toml}_mass_flow.png" --parity-chart "${CARD%.toml}_parity.png" --format json | tee "$WORK/fit.json"
log "card $CARD written"
