#!/usr/bin/env bash
# Issue 11's product measurement: `ladybug run SCENARIO --robots N --dt 0.01` of two builds
# side by side, per step = (time of --duration 1.1 − time of --duration 0.1) / 100 (110
# against 10 steps: start-up and outputs cancel), the two binaries run alternately (so the
# load of a shared machine falls on both alike), RUNS repetitions, medians, and the ratio
# old / new (> 1: the new is faster). Wall clock; RAYON_NUM_THREADS=THREADS for both.
# LONG (default 1.1) sets the long run's --duration: per step = (T(LONG) − T(0.1)) /
# ((LONG − 0.1) / 0.01); longer runs average a noisy machine's spells out.
#
#   benches/product_side_by_side.sh OLD_BINARY NEW_BINARY SCENARIO N RUNS [THREADS] [LONG]
#
# e.g. benches/product_side_by_side.sh /path/to/650d9d3/target/release/ladybug \
#        target/release/ladybug adaptive-ladybug 1000 3 2
set -euo pipefail
old=$1 new=$2 scenario=$3 n=$4 runs=$5 threads=${6:-2} dur=${7:-1.1}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
secs() { # binary duration -> wall seconds of the whole run
  local t0 t1
  t0=$(date +%s.%N)
  RAYON_NUM_THREADS=$threads "$1" run "$scenario" --robots "$n" --dt 0.01 --duration "$2" \
    --out "$dir/out" >/dev/null 2>&1
  t1=$(date +%s.%N)
  rm -rf "$dir/out"
  awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.4f", b - a}'
}
step_ms() { # binary -> ms per step
  local short long
  short=$(secs "$1" 0.1)
  long=$(secs "$1" "$dur")
  awk -v a="$short" -v b="$long" -v d="$dur" 'BEGIN {printf "%.3f", (b - a) / ((d - 0.1) / 0.01) * 1e3}'
}
o=() w=()
for _ in $(seq "$runs"); do
  o+=("$(step_ms "$old")")
  w+=("$(step_ms "$new")")
done
m() { printf '%s\n' "$@" | median; }
mo=$(m "${o[@]}") mw=$(m "${w[@]}")
echo "$scenario --robots $n --dt 0.01, --duration $dur against 0.1, $runs runs each, $threads threads, ms per step"
echo "  old ${o[*]} (median $mo) | new ${w[*]} (median $mw) | old/new $(awk -v a="$mo" -v b="$mw" 'BEGIN {printf "%.2f", a / b}')"
