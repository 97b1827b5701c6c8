#!/usr/bin/env bash
# The `ladybug cells` rows of docs/performance.md ("Degenerate layouts"): issue 15's
# configurations in the unit square, timed for each binary given (e.g. a build of commit
# 650d9d3 and this one), one run each, with the exit status.
#
#   bash docs/measure-cells-degenerate.sh OLD/ladybug target/release/ladybug
# (KEEP_INPUTS=DIR writes the inputs there and keeps them.)
set -euo pipefail
[ $# -gt 0 ] || { echo "usage: $0 LADYBUG..." >&2; exit 2; }
dir=${KEEP_INPUTS:-$(mktemp -d)}
mkdir -p "$dir"
[ -n "${KEEP_INPUTS:-}" ] || trap 'rm -rf "$dir"' EXIT
python3 - "$dir" <<'PY'
import json, random, sys
d = sys.argv[1]
sq = [[0, 0], [1, 0], [1, 1], [0, 1]]
two = {"kind": "gaussian-mixture", "offset": 0.0, "gaussians": [
    {"mean": [0.25, 0.25], "sigma": 0.18, "weight": 100.0},
    {"mean": [0.75, 0.75], "sigma": 0.18, "weight": 100.0}]}
paper = {"kind": "gaussian-mixture", "offset": 0.0, "gaussians": [
    {"mean": [1 / 6, 1 / 6], "sigma": 0.18, "weight": 100.0},
    {"mean": [5 / 6, 5 / 6], "sigma": 0.18, "weight": 100.0}]}
def dump(name, pos, dens):
    json.dump({"region": sq, "positions": pos, "density": dens}, open(f"{d}/{name}.json", "w"))
dump("line-10000", [[(i + 0.5) / 10000, 0.5] for i in range(10000)], two)
dump("diagonal-3000", [[(i + 0.5) / 3000, (i + 0.5) / 3000] for i in range(3000)], two)
u = random.Random(1)
dump("uniform-10000", [[u.random(), u.random()] for _ in range(10000)], two)
r = random.Random(7)
box = lambda n, side: [[0.5 + side * (r.random() - 0.5), 0.5 + side * (r.random() - 0.5)] for _ in range(n)]
dump("box-200-1e-6", box(200, 1e-6), two)
dump("box-2000-1e-6-paper", box(2000, 1e-6), paper)
dump("box-10-1e-9", box(10, 1e-9), two)
PY
for f in line-10000 diagonal-3000 uniform-10000 box-200-1e-6 box-2000-1e-6-paper box-10-1e-9; do
  for bin in "$@"; do
    start=$(date +%s.%N)
    set +e; "$bin" cells --quiet "$dir/$f.json" >"$dir/out.json" 2>"$dir/err.txt"; rc=$?; set -e
    end=$(date +%s.%N)
    printf '%-22s %-40s exit %d  %6.2f s  %s\n' "$f" "$bin" "$rc" "$(echo "$end - $start" | bc)" \
      "$(head -c 90 "$dir/err.txt")"
  done
done
