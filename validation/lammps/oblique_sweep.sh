#!/usr/bin/env bash
# Oblique sphere-wall impacts on both engines for one case card: the tangential restitution and rebound spin
# against the angle (docs/lammps.md, "Tangential"). Prints CSV: angle_deg,restitution,engine,e_t,spin_rad_s.
# Usage: validation/lammps/oblique_sweep.sh build/release/auger models/cases/study_flood_slice.toml > sweep.csv
set -euo pipefail
auger=${1:?path of the auger executable}
case_card=${2:?case card}
sets=(--set model.break_off=load_controlled --set model.rolling=none)
echo "angle_deg,restitution,engine,e_t,spin_rad_s"
for e in 1 0.5; do
  for angle in 5 10 15 20 25 30 35 40 45 50 55 60 65 70; do
    for engine in auger lammps; do
      json=$("$auger" dem impact "$case_card" --pair particle-wall --speed 0.5 --angle "$angle" --engine "$engine" \
             --steps-per-contact 500 "${sets[@]}" --set particle_wall.restitution="$e" --format json 2>/dev/null)
      /usr/bin/python3 -c 'import json,sys; j=json.loads(sys.argv[1]); print("%s,%s,%s,%.5f,%.4f" % (sys.argv[2], sys.argv[3], sys.argv[4], j["restitution_tangential"], j["rebound_spin_rad_s"]))' \
        "$json" "$angle" "$e" "$engine"
    done
  done
done
