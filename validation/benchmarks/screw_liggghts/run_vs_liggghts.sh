#!/usr/bin/env bash
# Side-by-side throughput of auger and LIGGGHTS on the conveyor slice (models/cases/study_flood_slice.toml): the
# same spheres in the same state, the same screw and tube (auger's STL export), the same materials, coefficients
# and time step, one thread / one rank, alternating the two codes run by run so that machine load hits both
# alike. Not part of the test suite. See README.md in this directory.
#
# Usage: run_vs_liggghts.sh [options]
#   --auger PATH          auger executable (default: build/release/auger, else build/ci/auger)
#   --liggghts PATH       LIGGGHTS executable (default: liggghts on PATH; Debian package liggghts)
#   --case FILE           periodic case card (default models/cases/study_flood_slice.toml)
#   --scratch DIR         work directory (default: $TMPDIR/auger-vs-liggghts)
#   --state-s S           simulated seconds of auger's run whose last frame both codes start from (default 0.3)
#   --steps N             timed steps of both codes (default 2000); each code's rate is the difference of a run
#                         of N steps and one of 0 steps (set-up removed), from wall-clock and from processor time
#   --repeats N           alternating repetitions per model (default 3)
#   --models "hertz jkr"  hertz: both without cohesion (like for like); jkr: auger's JKR against LIGGGHTS' sjkr
#                         (a cost comparison: the two laws differ)
#   --chord-tolerance M   STL chord tolerance [m] (default 1e-4)
#   --cohesion-j-m3 K     sjkr cohesion energy density (default: 1.5 γ / δ, γ the card's surface energy and δ
#                         auger's mean overlap of the state run: the sjkr force k π a² with a² = R* δ equals the
#                         JKR pull-off force 1.5 π γ R* at that overlap)
#   --perf yes|no         one perf record of each code's timed run for the time split (default yes if perf exists)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
auger=""
liggghts="$(command -v liggghts || true)"
case_file="$root/models/cases/study_flood_slice.toml"
scratch="${TMPDIR:-/tmp}/auger-vs-liggghts"
state_s=0.3
steps=2000
repeats=3
models="hertz jkr"
tolerance=1e-4
cohesion=""
perf_split=auto

while [[ $# -gt 0 ]]; do
  case "$1" in
    --auger) auger="$2"; shift 2 ;;
    --liggghts) liggghts="$2"; shift 2 ;;
    --case) case_file="$2"; shift 2 ;;
    --scratch) scratch="$2"; shift 2 ;;
    --state-s) state_s="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --models) models="$2"; shift 2 ;;
    --chord-tolerance) tolerance="$2"; shift 2 ;;
    --cohesion-j-m3) cohesion="$2"; shift 2 ;;
    --perf) perf_split="$2"; shift 2 ;;
    -h|--help) sed -n '2,22p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "run_vs_liggghts.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [[ -z "$auger" ]]; then
  for candidate in "$root/build/release/auger" "$root/build/ci/auger"; do
    if [[ -x "$candidate" ]]; then auger="$candidate"; break; fi
  done
fi
[[ -n "$auger" && -x "$auger" ]] ||
  { echo "run_vs_liggghts.sh: no auger executable; build one (cmake --workflow --preset release) or pass --auger" >&2; exit 2; }
[[ -n "$liggghts" && -x "$liggghts" ]] ||
  { echo "run_vs_liggghts.sh: LIGGGHTS not found; apt-get install -y --no-install-recommends liggghts" >&2; exit 2; }
[[ -x /usr/bin/python3 ]] && /usr/bin/python3 -c 'import vtk' 2> /dev/null ||
  { echo "run_vs_liggghts.sh: needs /usr/bin/python3 with vtk (Debian python3-vtk9)" >&2; exit 2; }
if [[ "$perf_split" == auto ]]; then command -v perf > /dev/null && perf_split=yes || perf_split=no; fi
mkdir -p "$scratch/logs"

hertz_sets=(--set model.normal=hertz --set particle_particle.surface_energy_j_m2=0 --set particle_wall.surface_energy_j_m2=0)
sets_of() { if [[ "$1" == hertz ]]; then echo "${hertz_sets[@]}"; fi; }  # jkr: the card as it is

# 1. The state: auger's run of state_s seconds without cohesion, its last VTK frame and the time of that frame.
state="$scratch/state"
if [[ ! -f "$state/run.json" ]]; then
  echo "run_vs_liggghts.sh: auger's state run ($state_s s simulated) ..." >&2
  rm -rf "$state"
  OMP_NUM_THREADS=1 "$auger" dem run "$case_file" --threads 1 "${hertz_sets[@]}" --set "run.duration_s=$state_s" \
      --out "$state" --vtk-every 1 --format json > "$state.json" 2> "$scratch/logs/state.log"
  cp "$state.json" "$state/run.json"
fi
frame=$(ls "$state"/vtk/particles_*.vtp | sort | tail -1)
frame_time=$(grep -o "timestep=\"[0-9.eE+-]*\"[^>]*$(basename "$frame")" "$state"/*.pvd | head -1 |
             sed 's/timestep="\([^"]*\)".*/\1/')
dt=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['columns']['time_step_s'])" "$state/run.json")
particles=$(/usr/bin/python3 -c "import json,sys; print(int(json.load(open(sys.argv[1]))['columns']['particles']))" "$state/run.json")
overlap=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['columns']['mean_overlap_ratio'])" "$state/run.json")
echo "state: $particles spheres at t = $frame_time s ($(basename "$frame")), dt = $dt s" >&2

# 2. The meshes at the frame's screw angle and the LIGGGHTS inputs.
"$auger" dem export-stl "$case_file" "${hertz_sets[@]}" --out "$scratch/stl" --time-s "$frame_time" \
    --chord-tolerance "$tolerance" --format json > "$scratch/logs/export.json"
if [[ -z "$cohesion" ]]; then  # 1.5 γ / δ: γ the card's surface energy (the state run set it to 0), δ = ratio × r
  gamma=$("$auger" dem export-stl "$case_file" --out "$scratch/stl-card" --chord-tolerance 1e-2 --format json |
          /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['particle_particle']['surface_energy_j_m2'])")
  radius=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['particle_radius_max_m'])" \
           "$scratch/stl/export.json")
  cohesion=$(awk -v g="$gamma" -v d="$overlap" -v r="$radius" 'BEGIN { printf "%.6g", 1.5 * g / (d * r) }')
fi
echo "sjkr cohesion energy density: $cohesion J/m^3" >&2
for m in hertz sjkr; do
  /usr/bin/python3 "$here/make_liggghts_input.py" "$scratch/stl/export.json" "$state/run.json" "$frame" \
      "$scratch/liggghts_$m" --model "$m" --cohesion-j-m3 "$cohesion"
done

cpu_of() { awk '{ print $2 + $3 }' "$1"; }   # /usr/bin/time -f '%e %U %S'
wall_of() { awk '{ print $1 }' "$1"; }

# One LIGGGHTS run of N steps: "WALL_S CPU_S LOOP_S CONTACTS_PER_PARTICLE" (whole process, and its Loop time).
run_liggghts() {  # model steps tag
  local dir="$scratch/liggghts_$1" log="$scratch/logs/$3.liggghts.log"
  (cd "$dir" && OMP_NUM_THREADS=1 /usr/bin/time -f '%e %U %S' -o "$log.time" "$liggghts" -in in.slice \
      -var nsteps "$2" -log "$log" > /dev/null 2>&1)
  local loop cn
  loop=$(awk '/^Loop time of/ { t = $4 } END { print t + 0 }' "$log")
  cn=$(awk '/^ *Step +Atoms/ { h = 1; next } h && NF == 4 && $1 ~ /^[0-9]+$/ { c = $4 } /^Loop time/ { h = 0 } END { print c + 0 }' "$log")
  echo "$(wall_of "$log.time") $(cpu_of "$log.time") $loop $cn"
}
# One auger run of the same trajectory to state_s + N steps: "WALL_S CPU_S CONTACTS_PER_PARTICLE" (contacts:
# pair + wall, each once, per particle at the last sample window).
run_auger() {  # model steps tag
  local duration out="$scratch/logs/$3.auger"
  duration=$(awk -v s="$state_s" -v n="$2" -v dt="$dt" 'BEGIN { printf "%.17g", s + n * dt }')
  rm -rf "$out"
  # shellcheck disable=SC2046
  OMP_NUM_THREADS=1 /usr/bin/time -f '%e %U %S' -o "$out.time" "$auger" dem run "$case_file" --threads 1 \
      $(sets_of "$1") --set "run.duration_s=$duration" --out "$out" --format json > "$out.json" 2> "$out.log"
  local cn
  cn=$(awk -F, 'NR > 1 { c = $(NF - 1) / $NF } END { print c + 0 }' "$out/samples.csv")
  echo "$(wall_of "$out.time") $(cpu_of "$out.time") $cn $(/usr/bin/python3 -c "import json,sys; print(int(json.load(open(sys.argv[1]))['columns']['steps']))" "$out.json")"
}

results="$scratch/results.tsv"
printf 'model\trepeat\tload1\tauger_ps_wall\tauger_ps_cpu\tliggghts_ps_wall\tliggghts_ps_cpu\tliggghts_ps_loop\tcpu_ratio\tauger_contacts\tliggghts_coordination\n' > "$results"
for model in $models; do
  lmodel=$([[ "$model" == jkr ]] && echo sjkr || echo hertz)
  for r in $(seq 1 "$repeats"); do
    load=$(cut -d' ' -f1 /proc/loadavg)
    tag="${model}_$r"
    one() {  # the code's two runs, 0 and N steps
      if [[ "$1" == auger ]]; then
        a0=$(run_auger "$model" 0 "${tag}_0"); a1=$(run_auger "$model" "$steps" "${tag}_n")
      else
        l0=$(run_liggghts "$lmodel" 0 "${tag}_0"); l1=$(run_liggghts "$lmodel" "$steps" "${tag}_n")
      fi
    }
    if (( r % 2 == 1 )); then one liggghts; one auger; else one auger; one liggghts; fi
    read -r aw0 ac0 _ as0 <<< "$a0"; read -r aw1 ac1 acn as1 <<< "$a1"
    read -r lw0 lc0 _ _ <<< "$l0"; read -r lw1 lc1 lloop lcn <<< "$l1"
    awk -v m="$model" -v r="$r" -v l="$load" -v n="$particles" -v s="$steps" -v as="$((as1 - as0))" \
        -v aw0="$aw0" -v aw1="$aw1" -v ac0="$ac0" -v ac1="$ac1" -v lw0="$lw0" -v lw1="$lw1" -v lc0="$lc0" \
        -v lc1="$lc1" -v lloop="$lloop" -v acn="$acn" -v lcn="$lcn" 'BEGIN {
          a_w = n * as / (aw1 - aw0); a_c = n * as / (ac1 - ac0)
          l_w = n * s / (lw1 - lw0); l_c = n * s / (lc1 - lc0); l_l = n * s / lloop
          printf "%s\t%s\t%s\t%.4g\t%.4g\t%.4g\t%.4g\t%.4g\t%.3f\t%.3f\t%.3f\n", m, r, l, a_w, a_c, l_w, l_c, l_l,
                 a_c / l_c, acn, lcn }' | tee -a "$results" >&2
  done
done

echo
echo "Conveyor slice ($particles spheres, dt $dt s, one thread / rank), particle-steps/s, median of $repeats"
echo "alternating repetitions; cpu = per processor second (the load-independent figure), ratio = auger/LIGGGHTS"
awk -F'\t' 'NR > 1 { m = $1; k = ++n[m]; for (c = 3; c <= 11; c++) v[m, c, k] = $c; if (!(m in seen)) { seen[m] = 1; order[++q] = m } }
  function median(m, c, k,   i, j, x, t) {
    for (i = 1; i <= k; i++) x[i] = v[m, c, i] + 0
    for (i = 1; i <= k; i++) for (j = i + 1; j <= k; j++) if (x[j] < x[i]) { t = x[i]; x[i] = x[j]; x[j] = t }
    return k % 2 ? x[(k + 1) / 2] : 0.5 * (x[k / 2] + x[k / 2 + 1])
  }
  END {
    printf "%-6s %-10s %-10s %-10s %-10s %-10s %-8s %-10s %-10s %-6s\n", "model", "auger_cpu", "LIGG_cpu", "ratio",
           "auger_wall", "LIGG_wall", "LIGG_loop", "auger_cpp", "LIGG_coord", "load"
    for (i = 1; i <= q; i++) { m = order[i]; k = n[m]
      printf "%-6s %-10.4g %-10.4g %-10.3f %-10.4g %-10.4g %-8.4g %-10.3f %-10.3f %-6.2f\n", m, median(m, 5, k),
             median(m, 7, k), median(m, 11 - 2, k), median(m, 4, k), median(m, 6, k), median(m, 8, k),
             median(m, 10, k), median(m, 11, k), median(m, 3, k) }
  }' "$results"
echo "(auger_cpp: pair + wall contacts per particle, each once; LIGG_coord: LIGGGHTS contact/atom, pair contacts"
echo " per particle counted at both spheres)"
echo "LIGGGHTS time split of the last timed run of each model:"
for model in $models; do
  log="$scratch/logs/${model}_${repeats}_n.liggghts.log"
  echo "  $model: $(grep -E '^(Pair|Neigh|Comm|Outpt|Modify|Other) +time' "$log" | sed 's/ time (%) = [0-9.e+-]* (\([0-9.]*\))/ \1 %/' | tr '\n' ',' | sed 's/,$//')"
done
if [[ "$perf_split" == yes ]]; then
  echo "auger time split (perf record of one timed run each, self time of the top symbols):"
  for model in $models; do
    duration=$(awk -v s="$state_s" -v n="$steps" -v dt="$dt" 'BEGIN { printf "%.17g", s + n * dt }')
    # shellcheck disable=SC2046
    perf record -q -o "$scratch/logs/perf_$model.data" "$auger" dem run "$case_file" --threads 1 $(sets_of "$model") \
        --set "run.duration_s=$duration" --format json > /dev/null 2>&1 || true
    echo "  $model:"
    perf report -i "$scratch/logs/perf_$model.data" --no-children --sort symbol --stdio 2> /dev/null |
      grep -E '^ +[0-9]' | head -8 | sed 's/^/    /'
  done
  echo "  (the perf runs include the fill and the state's $state_s s, not only the timed steps)"
fi
echo "raw runs: $results; inputs: $scratch/liggghts_hertz/in.slice, $scratch/liggghts_sjkr/in.slice"
