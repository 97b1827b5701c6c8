#!/usr/bin/env bash
# Side-by-side speed of two builds of the loop examples, one thread, run alternately
# (so that the load of a shared machine falls on both alike), medians of the µs per
# robot-step each run prints, and their ratio (old / new: > 1 means the new is faster).
#
#   benches/side_by_side.sh OLD_EXAMPLES_DIR NEW_EXAMPLES_DIR EXAMPLE N STEPS RUNS
#
# e.g. benches/side_by_side.sh /path/to/650d9d3/target/release/examples \
#        target/release/examples adaptive_loop 1000 100 7
# Extra environment (LADYBUG_SIMD=...) applies to the new build only.
set -euo pipefail
old=$1 new=$2 ex=$3 n=$4 steps=$5 runs=$6
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
per_step() { grep -o '[0-9.]* us per robot-step' | awk '{print $1}'; }
o=() w=()
for _ in $(seq "$runs"); do
  o+=("$(env -u LADYBUG_SIMD RAYON_NUM_THREADS=1 "$old/$ex" "$n" "$steps" | per_step)")
  w+=("$(RAYON_NUM_THREADS=1 "$new/$ex" "$n" "$steps" | per_step)")
done
mo=$(printf '%s\n' "${o[@]}" | median)
mw=$(printf '%s\n' "${w[@]}" | median)
echo "$ex $n x $steps, $runs runs each, 1 thread: old ${o[*]} (median $mo) | new ${w[*]} (median $mw) | old/new $(awk -v a="$mo" -v b="$mw" 'BEGIN {printf "%.2f", a / b}')"
