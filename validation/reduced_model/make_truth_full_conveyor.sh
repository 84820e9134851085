#!/usr/bin/env bash
# DEM truth of the full-conveyor transients (docs/reduced-model.md "Full-conveyor transients"): start-ups of the
# hopper-fed full conveyor models/cases/study_full.toml from an empty screw, at the contact point of the main job's
# last calibrated optimum (mu_pw 0.2, mu_pp 0.289, gamma 0.3 J/m^2, e 0.2, mu_r 0.15, rho_p 1043.96 kg/m^3), one
# single-thread run per speed, 6 s each. Each run directory (run.json, run.csv, samples.csv) is copied into
# models/reduced/truth/full_conveyor/startup_<RPM>rpm/, where `auger reduced dem-transient` reads it.
#
# Usage: validation/reduced_model/make_truth_full_conveyor.sh AUGER_EXE [WORK_DIR]
# Environment: SPEEDS (default "60 100 120 140"), DURATION_S (default 6.0), NICE (default 10).
# A run whose record already exists in WORK_DIR/runs is not rerun.
set -euo pipefail
AUGER=$(readlink -f "${1:?usage: make_truth_full_conveyor.sh AUGER_EXE [WORK_DIR]}")
WORK=${2:-${TMPDIR:-/tmp}/auger_truth_full}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SPEEDS=${SPEEDS:-60 100 120 140}
DURATION_S=${DURATION_S:-6.0}
NICE=${NICE:-10}
SETS=(--set particles.density_kg_m3=1043.96 --set particle_particle.friction=0.289
      --set particle_wall.friction=0.2 --set particle_particle.surface_energy_j_m2=0.3
      --set particle_particle.restitution=0.2 --set particle_wall.restitution=0.2
      --set particle_particle.rolling_friction=0.15 --set particle_wall.rolling_friction=0.15
      --set prefill.fill_level=0 --set "run.duration_s=$DURATION_S")
mkdir -p "$WORK/runs"
cd "$ROOT"
for rpm in $SPEEDS; do
  out="$WORK/runs/startup_${rpm}rpm"
  if [ ! -f "$out/run.json" ]; then
    echo "make_truth_full_conveyor: $rpm r/min, $DURATION_S s from empty (single thread)" >&2
    nice -n "$NICE" "$AUGER" dem run models/cases/study_full.toml --rpm "$rpm" --threads 1 "${SETS[@]}" --out "$out"
  fi
  dest="models/reduced/truth/full_conveyor/startup_${rpm}rpm"
  mkdir -p "$dest"
  cp "$out/run.json" "$out/run.csv" "$out/samples.csv" "$dest/"
done
