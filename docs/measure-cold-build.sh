#!/usr/bin/env bash
# The cold-build figures of docs/distributed.md ("Cost"): the README's first command's build
# (`cargo build --release --locked -p ladybug`, what `cargo run --release -- reproduce`
# compiles) from an empty target directory, with the registry already downloaded, for
# each REV given (a commit), optionally with extra cargo arguments after `--`:
#
#   bash docs/measure-cold-build.sh 72cec5d HEAD             # before the runtime, and now
#   bash docs/measure-cold-build.sh HEAD -- --features swarm # now, with the swarm
#
# Prints per revision the crates compiled, the wall time and the CPU time (user + sys, the
# figure that depends least on what else the machine runs). Each build takes minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
revs=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do revs+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
extra=("$@")
[ ${#revs[@]} -gt 0 ] || { echo "usage: $0 REV... [-- cargo args]" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for rev in "${revs[@]}"; do
  dir="$work/$rev"
  mkdir -p "$dir"
  git archive "$rev" | tar -x -C "$dir"
  (cd "$dir" && cargo fetch --locked -q)
  start=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$work/time" \
    cargo build --release --locked -p ladybug "${extra[@]}" --manifest-path "$dir/Cargo.toml" \
    --target-dir "$dir/target" 2>"$work/log"
  end=$(date +%s.%N)
  crates=$(grep -c '^ *Compiling ' "$work/log" || true)
  read -r user sys <"$work/time"
  printf '%s %s: %s crates, %.0f s wall, %.0f s CPU (user %.0f + sys %.0f)\n' \
    "$rev" "${extra[*]:-}" "$crates" "$(echo "$end - $start" | bc)" \
    "$(echo "$user + $sys" | bc)" "$user" "$sys"
  rm -rf "$dir"
done
