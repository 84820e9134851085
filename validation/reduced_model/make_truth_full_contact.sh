#!/usr/bin/env bash
# DEM truth of the full conveyor across contact parameters (docs/reduced-model.md "Full-conveyor surrogate"): each
# row of full_conveyor_contact_design.csv (a Plackett-Burman 8-run design over the campaign's seven factors at their
# screening levels, then six points around the main job's optimum) is run twice with `auger dem run`: on the
# hopper-fed full conveyor models/cases/study_full.toml (pre-filled, 3 s = 5 revolutions at 100 r/min, MSER cut) and
# on the flood-fed periodic slice models/cases/study_flood_slice.toml (the slice proxy), one thread each, particle
# density 1043.96 kg/m^3. The truth tables it writes are described at the end; make_wheat_flour_full_card.sh fits
# models/reduced/wheat_flour_full.toml on them.
#
# Usage: validation/reduced_model/make_truth_full_contact.sh AUGER_EXE [WORK_DIR]
# Environment: FULL_DURATION_S (default 3.0), NICE (default 10). A run whose record exists in WORK_DIR is reused.
set -euo pipefail
AUGER=$(readlink -f "${1:?usage: make_truth_full_contact.sh AUGER_EXE [WORK_DIR]}")
WORK=${2:-${TMPDIR:-/tmp}/auger_truth_full_contact}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
DESIGN=validation/reduced_model/full_conveyor_contact_design.csv
FULL_DURATION_S=${FULL_DURATION_S:-3.0}
NICE=${NICE:-10}
HELD=(--set particles.density_kg_m3=1043.96)
cd "$ROOT"
mkdir -p "$WORK"
IFS=, read -r -a header < "$DESIGN"
while IFS=, read -r -a f; do
  [ "${f[0]}" = point ] && continue
  sets=()
  for ((i = 3; i < ${#header[@]}; ++i)); do sets+=(--set "${header[$i]}=${f[$i]}"); done
  for kind in full slice; do
    out="$WORK/${f[0]}_$kind"
    if [ ! -s "$out/run.json" ]; then
      case=models/cases/study_flood_slice.toml; extra=()
      if [ "$kind" = full ]; then case=models/cases/study_full.toml; extra=(--set "run.duration_s=$FULL_DURATION_S"); fi
      echo "make_truth_full_contact: ${f[0]} $kind (${sets[*]})" >&2
      rm -rf "$out"
      nice -n "$NICE" "$AUGER" dem run "$case" --rpm "${f[2]}" --threads 1 "${HELD[@]}" "${sets[@]}" "${extra[@]}" \
        --out "$out" --format json > "$out.json"
    fi
  done
done < "$DESIGN"
# The truth tables (design order): models/reduced/truth/full_conveyor_contact.csv holds one row per full-conveyor
# run (its run.csv row, led by the design's point name), then the steady part of the four committed start-ups from
# empty (models/reduced/truth/full_conveyor/startup_<RPM>rpm, points s60 ... s140: the speed dependence at c0's
# contact point); full_conveyor_contact_slice.csv the slice runs of the same design points.
python3 - "$WORK" "$DESIGN" <<'PY'
import csv, sys
work, design = sys.argv[1], sys.argv[2]
points = [r["point"] for r in csv.DictReader(open(design))]
def write(path, runs):
    rows = []
    for point, run_dir in runs:
        r = next(csv.DictReader(open(f"{run_dir}/run.csv")))
        rows.append({"point": point, **r})
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {path}", file=sys.stderr)
startups = [(f"s{rpm}", f"models/reduced/truth/full_conveyor/startup_{rpm}rpm") for rpm in (60, 100, 120, 140)]
write("models/reduced/truth/full_conveyor_contact.csv",
      [(p, f"{work}/{p}_full") for p in points] + startups)
write("models/reduced/truth/full_conveyor_contact_slice.csv", [(p, f"{work}/{p}_slice") for p in points])
PY
