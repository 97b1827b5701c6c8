#!/usr/bin/env bash
# The swarm's cost figures in docs/distributed.md: lock-step round latency p50/p99 at
# n = 4, 8, 16, 32 robots with and without --range, messages and bytes per robot-step, and
# the controller's CPU against the whole processes'. Loopback only (127.0.0.1, ports
# 18000-18100). About 2-4 minutes on 2 cores. Needs python3 (for the table).
#
#   bash docs/measure-swarm.sh [out-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/measure-swarm}
mkdir -p "$out"
# LADYBUG=path: use that build instead of building one.
if [ -z "${LADYBUG:-}" ]; then cargo build --release --locked --features swarm -q; fi
bin=${LADYBUG:-target/release/ladybug}
for n in 4 8 16 32; do
  for range in none 0.6; do
    dir="$out/n$n-range-$range"
    args=(swarm nonadaptive-basic --robots "$n" --duration 2 --port-base 18000 --out "$dir" --swarm-id "measure-$n-$range")
    if [ "$range" != none ]; then args+=(--range "$range"); fi
    "$bin" "${args[@]}"
  done
done
python3 - "$out" <<'PY'
import json, pathlib, sys
out = pathlib.Path(sys.argv[1])
print("| n | range | rounds | round p50 ms | round p99 ms | state msgs sent / robot-step | bytes sent / robot-step | msgs received / robot-step | bytes received / robot-step | telemetry bytes / robot-step | not-controller CPU share | uncertified rounds |")
print("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for n in (4, 8, 16, 32):
    for r in ("none", "0.6"):
        s = json.loads((out / f"n{n}-range-{r}" / "swarm.json").read_text())
        p = s["per_robot_step"]; lat = s["round_latency"]
        unc = sum(x["uncertified_rounds"] for x in s["robots"])
        print(f"| {n} | {r} | {s['rounds']} | {lat['p50_ms']:.2f} | {lat['p99_ms']:.2f} | "
              f"{p['state_messages_sent']:.2f} | {p['state_bytes_sent']:.0f} | {p['state_messages_received']:.2f} | "
              f"{p['state_bytes_received']:.0f} | {p['telemetry_bytes_sent']:.0f} | {s['cpu']['not_controller_share']:.3f} | {unc} |")
PY
