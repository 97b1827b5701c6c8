#!/usr/bin/env bash
# Side-by-side speed of two builds of the loop examples, one thread, run alternately
# (so that the load of a shared machine falls on both alike): medians of the µs per
# robot-step each run prints (wall clock) and of the process's CPU time (user + sys from
# /usr/bin/time, set-up included, divided by n × steps; not inflated when other processes
# share the cores), and their ratios (old / new: > 1 means the new is faster).
#
#   benches/side_by_side.sh OLD_EXAMPLES_DIR NEW_EXAMPLES_DIR EXAMPLE N STEPS RUNS [ARGS...]
#
# ARGS go to the example after N and STEPS (e.g. `rule_cost 1000 100 15 auto adaptive`).
#
# e.g. benches/side_by_side.sh /path/to/650d9d3/target/release/examples \
#        target/release/examples adaptive_loop 1000 100 7
# Extra environment (LADYBUG_SIMD=...) applies to the new build only.
set -euo pipefail
old=$1 new=$2 ex=$3 n=$4 steps=$5 runs=$6
shift 6
extra=("$@")
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
per_step() { grep -o '[0-9.]* us per robot-step' | awk '{print $1}'; }
cpu() { # run, print "wall cpu" per robot-step in µs
  local out
  out=$( { /usr/bin/time -f "cpu %U %S" "$@" "$n" "$steps" "${extra[@]}"; } 2>&1 )
  local wall; wall=$(echo "$out" | per_step)
  echo "$wall $(echo "$out" | awk -v k=$((n * steps)) '/^cpu/ {printf "%.3f", ($2 + $3) / k * 1e6}')"
}
ow=() oc=() nw=() nc=()
for _ in $(seq "$runs"); do
  read -r a b <<<"$(cpu env -u LADYBUG_SIMD RAYON_NUM_THREADS=1 "$old/$ex")"; ow+=("$a"); oc+=("$b")
  read -r a b <<<"$(cpu env RAYON_NUM_THREADS=1 "$new/$ex")"; nw+=("$a"); nc+=("$b")
done
m() { printf '%s\n' "$@" | median; }
r() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
mow=$(m "${ow[@]}") moc=$(m "${oc[@]}") mnw=$(m "${nw[@]}") mnc=$(m "${nc[@]}")
echo "$ex $n x $steps ${extra[*]}, $runs runs each, 1 thread, us per robot-step"
echo "  wall: old ${ow[*]} (median $mow) | new ${nw[*]} (median $mnw) | old/new $(r "$mow" "$mnw")"
echo "  cpu:  old ${oc[*]} (median $moc) | new ${nc[*]} (median $mnc) | old/new $(r "$moc" "$mnc")"
