#!/usr/bin/env bash
# The figure of docs/distributed.md: an asynchronous swarm of 8 robot processes with 10%
# loss and a 20 ms delay, robot 3 killed at t = 2 (trajectories, H and own_cells_area).
# Loopback only (127.0.0.1, ports 18200-18210). About 10 s.
#
#   bash docs/regenerate-swarm-figure.sh
set -euo pipefail
cd "$(dirname "$0")/.."
# LADYBUG=path: use that build instead of building one.
if [ -z "${LADYBUG:-}" ]; then cargo build --release --locked --features swarm -q; fi
bin=${LADYBUG:-target/release/ladybug}
out=out/swarm-figure
rm -rf "$out"
"$bin" swarm nonadaptive-basic --robots 8 --duration 5 --mode async \
  --period-ms 10 --drop 0.1 --delay-ms 20 --kill 3@2 --port-base 18200 --out "$out"
for f in configuration cost own-cells-area; do
  cp "$out/$f.png" "docs/figures/swarm-async-death-$f.png"
done
