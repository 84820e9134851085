#!/usr/bin/env bash
# Threads on a shared machine: the conveyor slice (models/cases/study_flood_slice.toml) on 1 and on 2 threads,
# on the machine as it is ("idle") and beside a one-core busy loop ("busy"), alternating the order of the runs
# per repetition so that load hits every configuration alike. The fill phase is removed by differencing a
# short and a long run: rate = particles × (steps_long − steps_short) / (seconds_long − seconds_short), from
# wall-clock and from processor time (user + system of the whole process). The load average is recorded with
# every pair of runs. Not part of the test suite.
#
# Usage: run_slice_threads.sh [options]
#   --auger "PATH ..."   auger executables to compare, each one run in every configuration (default:
#                        build/release/auger, else build/ci/auger); an entry K=V,K2=V2@PATH runs PATH with that
#                        environment (e.g. GOMP_SPINCOUNT=300000@build/release/auger)
#   --case FILE          case card (default models/cases/study_flood_slice.toml)
#   --short S --long L   simulated seconds of the two runs that are differenced (default 0.1 and 0.3)
#   --repeats N          alternating repetitions (default 3)
#   --conditions "idle busy"
#   --env "K=V ..."      environment for every auger run (e.g. "OMP_WAIT_POLICY=passive")
#   --out DIR            raw table and logs (default: $TMPDIR/auger-slice-threads)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
augers=""
case_file="$root/models/cases/study_flood_slice.toml"
short_s=0.1
long_s=0.3
repeats=3
conditions="idle busy"
run_env=""
out="${TMPDIR:-/tmp}/auger-slice-threads"

while [[ $# -gt 0 ]]; do
  case "$1" in
    --auger) augers="$2"; shift 2 ;;
    --case) case_file="$2"; shift 2 ;;
    --short) short_s="$2"; shift 2 ;;
    --long) long_s="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --conditions) conditions="$2"; shift 2 ;;
    --env) run_env="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,18p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "run_slice_threads.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [[ -z "$augers" ]]; then
  for candidate in "$root/build/release/auger" "$root/build/ci/auger"; do
    if [[ -x "$candidate" ]]; then augers="$candidate"; break; fi
  done
fi
for a in $augers; do
  [[ -x "${a#*@}" ]] || { echo "run_slice_threads.sh: '${a#*@}' is not an executable (build auger or pass --auger)" >&2; exit 2; }
done
[[ -n "$augers" ]] || { echo "run_slice_threads.sh: no auger executable; pass --auger PATH" >&2; exit 2; }
[[ -f "$case_file" ]] || { echo "run_slice_threads.sh: no case card '$case_file'" >&2; exit 2; }
mkdir -p "$out"

busy_pid=""
stop_busy() { if [[ -n "$busy_pid" ]]; then kill "$busy_pid" 2> /dev/null || true; wait "$busy_pid" 2> /dev/null || true; busy_pid=""; fi; }
trap stop_busy EXIT

# One run: "WALL_S CPU_S STEPS PARTICLES" of `auger dem run CASE --threads T` for D simulated seconds.
one_run() {  # auger threads duration tag
  local json="$out/$4.json" timing="$out/$4.time" exe="${1#*@}" own_env=""
  [[ "$1" == *@* ]] && own_env="${1%%@*}"
  env $run_env ${own_env//,/ } /usr/bin/time -f '%e %U %S' -o "$timing" "$exe" dem run "$case_file" --threads "$2" \
      --set "run.duration_s=$3" --format json > "$json" 2> "$out/$4.log"
  local steps particles
  steps=$(sed -n 's/.*"steps": *\([0-9.]*\).*/\1/p' "$json" | head -1)
  particles=$(sed -n 's/.*"particles": *\([0-9.]*\).*/\1/p' "$json" | head -1)
  awk -v s="$steps" -v n="$particles" '{ printf "%s %s %s %s\n", $1, $2 + $3, s, n }' "$timing"
}

results="$out/results.tsv"
printf 'repeat\tcondition\tauger\tthreads\tload1\tps_wall\tps_cpu\twall_s\tcpu_s\tparticles\n' > "$results"
for r in $(seq 1 "$repeats"); do
  cond_list=$conditions
  (( r % 2 == 0 )) && cond_list=$(echo "$conditions" | tr ' ' '\n' | tac | tr '\n' ' ')
  for cond in $cond_list; do
    if [[ "$cond" == busy ]]; then timeout 600 sh -c 'while :; do :; done' & busy_pid=$!; sleep 1; fi
    configs=()
    ai=0
    for a in $augers; do ai=$((ai + 1)); for t in 1 2; do configs+=("$ai:$a:$t"); done; done
    (( r % 2 == 0 )) && configs=($(printf '%s\n' "${configs[@]}" | tac))
    for cfg in "${configs[@]}"; do
      IFS=: read -r ai a t <<< "$cfg"
      load=$(cut -d' ' -f1 /proc/loadavg)
      read -r w1 c1 s1 n1 <<< "$(one_run "$a" "$t" "$short_s" "r${r}_${cond}_a${ai}_t${t}_short")"
      read -r w2 c2 s2 n2 <<< "$(one_run "$a" "$t" "$long_s" "r${r}_${cond}_a${ai}_t${t}_long")"
      awk -v r="$r" -v c="$cond" -v a="$ai" -v t="$t" -v l="$load" -v w1="$w1" -v w2="$w2" -v c1="$c1" \
          -v c2="$c2" -v s1="$s1" -v s2="$s2" -v n="$n2" 'BEGIN {
            ps = n * (s2 - s1)
            printf "%s\t%s\t%s\t%s\t%s\t%.4g\t%.4g\t%.2f\t%.2f\t%s\n", r, c, a, t, l, ps / (w2 - w1), ps / (c2 - c1),
                   w2 - w1, c2 - c1, n }' | tee -a "$results" >&2
    done
    stop_busy
  done
done

echo
echo "Slice particle-steps/s (median over $repeats repetitions; wall = throughput, cpu = per processor second)"
i=0; for a in $augers; do i=$((i + 1)); echo "  auger $i: $a"; done
awk -F'\t' 'NR > 1 { key = $2 "\t" $3; m = ++n[key, $4]; w[key, $4, m] = $6; c[key, $4, m] = $7; l[key, m] = $5
                     if (!(key in seen)) { seen[key] = 1; order[++k] = key } }
  function median(arr, key, t, m,   i, j, x, tmp) {
    for (i = 1; i <= m; i++) x[i] = arr[key, t, i] + 0
    for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (x[j] < x[i]) { tmp = x[i]; x[i] = x[j]; x[j] = tmp }
    return m % 2 ? x[(m + 1) / 2] : 0.5 * (x[m / 2] + x[m / 2 + 1])
  }
  END {
    printf "%-6s %-6s %-10s %-10s %-8s %-10s %-10s\n", "cond", "auger", "1t_wall", "2t_wall", "2t/1t", "1t_cpu", "2t_cpu"
    for (q = 1; q <= k; q++) {
      key = order[q]; split(key, f, "\t")
      a = median(w, key, 1, n[key, 1]); b = median(w, key, 2, n[key, 2])
      printf "%-6s %-6s %-10.4g %-10.4g %-8.3f %-10.4g %-10.4g\n", f[1], f[2], a, b, b / a,
             median(c, key, 1, n[key, 1]), median(c, key, 2, n[key, 2])
    }
  }' "$results"
echo "raw runs: $results"
