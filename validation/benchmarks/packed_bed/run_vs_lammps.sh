#!/usr/bin/env bash
# Side-by-side throughput of auger and LAMMPS on the packed bed of issue #3 (same bed, same model, same
# thread/rank count), alternating the two codes run by run so that machine load hits both alike.
# Not part of the test suite. See README.md in this directory.
#
# Usage: run_vs_lammps.sh [options]
#   --auger PATH        auger executable (default: build/release/auger, else build/ci/auger)
#   --inputs DIR        LAMMPS inputs settle.in and bench.in (default: lammps/ beside this script)
#   --scratch DIR       work directory for LAMMPS data/logs and the auger bed cache (default: $TMPDIR/auger-vs-lammps)
#   --sizes "20k 100k"  beds (20k = 32x32x20, 100k = 71x71x20)
#   --models "hertz jkr"
#   --threads "1 2"     OpenMP threads for auger = MPI ranks for LAMMPS
#   --repeats N         alternating repetitions per configuration (default 3)
#   --steps N           timed steps per timed run of either code (default 2000, bench.in's default)
#   --timed-runs N      timed runs per auger run, the fastest reported (default 2: bench.in times two runs and
#                       the faster is LAMMPS's figure); the first run's figure is kept too (auger_first_ps)
#   --auger-bed KIND    lammps (default): auger starts from LAMMPS's settled data file, so both time the very
#                       same bed; own: auger settles its own bed (cached under the scratch directory)
#   --host-probe PATH   host_probe executable, run before each repetition (default: the one built beside
#                       --auger, validation/benchmarks/packed_bed/host_probe; none: skip): the host's
#                       core-to-core round trip and two-core slowdown go into the raw table
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
auger=""
inputs="$here/lammps"
scratch="${TMPDIR:-/tmp}/auger-vs-lammps"
sizes="20k 100k"
models="hertz jkr"
threads_list="1 2"
repeats=3
steps=2000
timed_runs=2
auger_bed=lammps
host_probe=""

while [[ $# -gt 0 ]]; do
  case "$1" in
    --auger) auger="$2"; shift 2 ;;
    --inputs) inputs="$2"; shift 2 ;;
    --scratch) scratch="$2"; shift 2 ;;
    --sizes) sizes="$2"; shift 2 ;;
    --models) models="$2"; shift 2 ;;
    --threads) threads_list="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --timed-runs) timed_runs="$2"; shift 2 ;;
    --auger-bed) auger_bed="$2"; shift 2 ;;
    --host-probe) host_probe="$2"; shift 2 ;;
    -h|--help) sed -n '2,22p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "run_vs_lammps.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

if [[ -z "$auger" ]]; then
  for candidate in "$root/build/release/auger" "$root/build/ci/auger"; do
    if [[ -x "$candidate" ]]; then auger="$candidate"; break; fi
  done
fi
if [[ -z "$auger" || ! -x "$auger" ]]; then
  echo "run_vs_lammps.sh: no auger executable; build one (cmake --workflow --preset release) or pass --auger PATH" >&2
  exit 2
fi
if [[ -z "$host_probe" ]]; then
  host_probe="$(dirname "$auger")/validation/benchmarks/packed_bed/host_probe"
  [[ -x "$host_probe" ]] || host_probe=none
fi
if [[ "$host_probe" != none && ! -x "$host_probe" ]]; then
  echo "run_vs_lammps.sh: host probe '$host_probe' is not an executable; build it (target host_probe) or pass --host-probe none" >&2
  exit 2
fi
if ! command -v lmp > /dev/null; then
  echo "run_vs_lammps.sh: LAMMPS (lmp) is not installed; install it with: apt-get install -y lammps" >&2
  exit 2
fi
for f in settle.in bench.in; do
  if [[ ! -f "$inputs/$f" ]]; then
    echo "run_vs_lammps.sh: $inputs/$f missing; pass --inputs DIR holding settle.in and bench.in" >&2
    exit 2
  fi
done

mkdir -p "$scratch/run" "$scratch/data" "$scratch/auger-cache" "$scratch/logs"
cp "$inputs/settle.in" "$inputs/bench.in" "$scratch/run/"

particles_of() { case "$1" in 20k) echo 20480 ;; 100k) echo 100820 ;; *) echo "unknown size $1" >&2; exit 2 ;; esac; }
nxy_of() { case "$1" in 20k) echo 32 ;; 100k) echo 71 ;; esac; }

lammps() {  # lammps RANKS ARGS... (LAMMPS runs one OpenMP thread per rank)
  local ranks="$1"; shift
  if [[ "$ranks" == 1 ]]; then
    OMP_NUM_THREADS=1 lmp "$@"
  else
    OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np "$ranks" lmp "$@"
  fi
}

# Settle both beds once (LAMMPS: settle.in on 2 ranks; auger: its own cache of the settled bed).
for size in $sizes; do
  if [[ ! -f "$scratch/data/settled_$size.data" ]]; then
    echo "settling the LAMMPS $size bed (minutes) ..." >&2
    (cd "$scratch/run" && lammps 2 -in settle.in -var nxy "$(nxy_of "$size")" -var nz 20 -var tag "$size" \
        -log "$scratch/logs/settle_$size.log" > /dev/null)
  fi
  if [[ "$auger_bed" == own ]]; then
  echo "settling (or loading) the auger $size bed ..." >&2
  "$auger" bench packed-bed --particles "$(particles_of "$size")" --steps 1 --relax-steps 0 \
      --settled-cache "$scratch/auger-cache" --format json > "$scratch/logs/auger_settle_$size.json"
  fi
done

# One LAMMPS run: "WALL CPU" particle-steps/s of the faster of bench.in's two timed runs; CPU = WALL divided by
# the "%CPU use" LAMMPS prints after the loop (the throughput had each rank a whole core: load-independent).
run_lammps() {  # size model ranks log
  (cd "$scratch/run" && lammps "$3" -in bench.in -var tag "$1" -var model "$2" -var nsteps "$steps" -log "$4" \
      > /dev/null)
  # Loop-time lines: relax run (skipped), timed runs 1 and 2, the final "run 0".
  awk '/^Loop time of/ { ++loops; t = $4; n = $(NF-1); s = $(NF-4); r = (loops > 1 && s > 0) ? n * s / t : 0 }
       /% CPU use with/ { c = $1 + 0; if (r > best) { best = r; bestc = (c > 0 ? r / (c / 100) : r) }; r = 0 }
       END { if (best > 0) printf "%.6g %.6g\n", best, bestc; else print "nan nan" }' "$4"
}
# One auger run: "WALL CPU FIRST", CPU = particle-steps per processor second × threads (both of the fastest
# timed run, as LAMMPS's), FIRST = wall-clock throughput of the first timed run alone.
run_auger() {  # size model threads json
  local bed=(--settled-cache "$scratch/auger-cache")
  if [[ "$auger_bed" == lammps ]]; then bed=(--lammps-data "$scratch/data/settled_$1.data"); fi
  # Threads bound one per core, as mpirun binds LAMMPS's ranks (`mpirun --report-bindings`: rank r on core r);
  # unbound, the 2-thread throughput of the same binary varied by 15 % from one half hour to the next (docs).
  OMP_PROC_BIND=close OMP_PLACES=cores \
  "$auger" bench packed-bed --particles "$(particles_of "$1")" --model "$2" --threads "$3" --steps "$steps" \
      --timed-runs "$timed_runs" --relax-steps 1000 "${bed[@]}" --format json > "$4" 2> /dev/null
  local wall cpu first
  wall=$(sed -n 's/.*"particle_steps_per_s": *\([0-9.eE+-]*\).*/\1/p' "$4")
  cpu=$(sed -n 's/.*"particle_steps_per_cpu_s": *\([0-9.eE+-]*\).*/\1/p' "$4")
  first=$(tr -d ' \n' < "$4" | sed -n 's/.*"run_wall_s":\[\([0-9.eE+-]*\).*/\1/p')
  awk -v w="$wall" -v c="$cpu" -v t="$3" -v f="$first" -v n="$(particles_of "$1")" -v s="$steps" \
      'BEGIN { printf "%.6g %.6g %.6g\n", w, c * t, (f > 0 ? n * s / f : 0) }'
}

# The host's state now: "ROUND_TRIP_NS SLOWDOWN" (nan nan without a probe or its figures).
probe_host() {
  local state=""
  if [[ "$host_probe" != none ]]; then  # a machine with one processor prints no figures
    state=$("$host_probe" |
      sed -n 's/.*"core_to_core_round_trip_ns": *\([0-9.eE+-]*\).*"two_core_slowdown": *\([0-9.eE+-]*\).*/\1 \2/p')
  fi
  echo "${state:-nan nan}"
}

results="$scratch/results.tsv"
printf 'size\tmodel\tthreads\trepeat\tlammps_ps\tauger_ps\tratio\tlammps_cpu_ps\tauger_cpu_ps\tcpu_ratio\tauger_first_ps\thost_rtt_ns\thost_slowdown\n' \
  > "$results"
for size in $sizes; do
  for model in $models; do
    for t in $threads_list; do
      for r in $(seq 1 "$repeats"); do
        base="$scratch/logs/${size}_${model}_${t}_$r"
        read -r rtt slowdown <<< "$(probe_host)"
        if (( r % 2 == 1 )); then  # alternate which code goes first
          l=$(run_lammps "$size" "$model" "$t" "$base.lammps.log"); a=$(run_auger "$size" "$model" "$t" "$base.auger.json")
        else
          a=$(run_auger "$size" "$model" "$t" "$base.auger.json"); l=$(run_lammps "$size" "$model" "$t" "$base.lammps.log")
        fi
        read -r lw lc <<< "$l"
        read -r aw ac af <<< "$a"
        ratio=$(awk -v a="$aw" -v l="$lw" 'BEGIN { if (l > 0) printf "%.3f", a / l; else print "nan" }')
        cpu_ratio=$(awk -v a="$ac" -v l="$lc" 'BEGIN { if (l > 0) printf "%.3f", a / l; else print "nan" }')
        printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$size" "$model" "$t" "$r" "$lw" "$aw" "$ratio" \
          "$lc" "$ac" "$cpu_ratio" "$af" "$rtt" "$slowdown" | tee -a "$results" >&2
      done
    done
  done
done

echo
echo "Packed bed, particle-steps/s (median over $repeats alternating runs; ratio = auger/LAMMPS with its min-max;"
echo "cpu = throughput per whole core, from each code's processor time: the load-independent comparison)"
printf '%-5s %-6s %-7s %-10s %-10s %-6s %-11s %-10s %-10s %-6s\n' size model threads LAMMPS auger ratio range \
  LAMMPS_cpu auger_cpu ratio
awk -F'\t' 'NR > 1 { key = $1 "\t" $2 "\t" $3; m = ++n[key]
                     for (c = 5; c <= 13; c++) v[key, c, m] = $c
                     if (!(key in seen)) { seen[key] = 1; order[++k] = key } }
  function median(key, c, m,   i, j, x, tmp) {
    for (i = 1; i <= m; i++) x[i] = v[key, c, i] + 0
    for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (x[j] < x[i]) { tmp = x[i]; x[i] = x[j]; x[j] = tmp }
    return m % 2 ? x[(m + 1) / 2] : 0.5 * (x[m / 2] + x[m / 2 + 1])
  }
  END {
    for (q = 1; q <= k; q++) {
      key = order[q]; m = n[key]; split(key, f, "\t")
      lo = 1e300; hi = 0
      for (i = 1; i <= m; i++) { r = v[key, 7, i] + 0; if (r < lo) lo = r; if (r > hi) hi = r }
      printf "%-5s %-6s %-7s %-10.4g %-10.4g %-6.2f %-11s %-10.4g %-10.4g %-6.2f\n", f[1], f[2], f[3],
             median(key, 5, m), median(key, 6, m), median(key, 7, m), sprintf("%.2f-%.2f", lo, hi),
             median(key, 8, m), median(key, 9, m), median(key, 10, m)
    }
    # Thread speed-ups: the median throughput at T threads over the median at 1, per code (auger also from its
    # first timed run alone, the figure of one run per repetition), with the medians of the host probe during the
    # T-thread runs (round trip of a cache line between the first two processors; two-core slowdown).
    header = 0
    for (q = 1; q <= k; q++) {
      key = order[q]; split(key, f, "\t")
      one = f[1] "\t" f[2] "\t1"
      if (f[3] == 1 || !(one in n)) continue
      if (!header) {
        printf "\nSpeed-up from 1 to T threads (ranks), ratio of the medians\n"
        printf "%-5s %-6s %-7s %-8s %-8s %-12s %-12s %-8s\n", "size", "model", "threads", "LAMMPS", "auger", "auger_first",
               "host_rtt_ns", "slowdown"
        header = 1
      }
      m = n[key]; m1 = n[one]
      printf "%-5s %-6s %-7s %-8.3f %-8.3f %-12.3f %-12.0f %-8.3f\n", f[1], f[2], f[3],
             median(key, 5, m) / median(one, 5, m1), median(key, 6, m) / median(one, 6, m1),
             (median(one, 11, m1) > 0 ? median(key, 11, m) / median(one, 11, m1) : 0), median(key, 12, m),
             median(key, 13, m)
    }
  }' "$results"
echo "raw runs: $results"
