#!/usr/bin/env bash
# Issue 11's 2-thread target: one build's loop example on 1 and on 2 threads, run
# alternately (so that a slow spell of a shared machine falls on both alike), RUNS
# rounds, medians of the µs per robot-step each run prints (wall clock), and the
# speed-up (1 thread / 2 threads). Then the check that the two cores are real: two
# 1-thread copies side by side, against one alone.
#
#   benches/threads_side_by_side.sh EXAMPLES_DIR EXAMPLE N STEPS RUNS
#
# e.g. benches/threads_side_by_side.sh target/release/examples nonadaptive_loop 10000 100 5
set -euo pipefail
dir=$1 ex=$2 n=$3 steps=$4 runs=$5
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
per_step() { grep -o '[0-9.]* us per robot-step' | awk '{print $1}'; }
one() { RAYON_NUM_THREADS=$1 "$dir/$ex" "$n" "$steps" | per_step; }
t1=() t2=()
for _ in $(seq "$runs"); do
  t1+=("$(one 1)")
  t2+=("$(one 2)")
done
m() { printf '%s\n' "$@" | median; }
m1=$(m "${t1[@]}") m2=$(m "${t2[@]}")
echo "$ex $n x $steps, $runs rounds, us per robot-step (wall)"
echo "  1 thread ${t1[*]} (median $m1) | 2 threads ${t2[*]} (median $m2) | speed-up $(awk -v a="$m1" -v b="$m2" 'BEGIN {printf "%.2f", a / b}')"
pair=$( { one 1 & one 1; wait; } | tr '\n' ' ')
echo "  two 1-thread copies side by side: $pair| one alone: $(one 1)"
