#!/usr/bin/env bash
# Regenerates the figures the README and docs embed (docs/figures/*.png) from a fresh
# `ladybug reproduce` run. Usage: bash docs/regenerate-figures.sh
# (docs/figures/scaling.svg comes from the step bench instead: see docs/performance.md.)
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(mktemp -d)
cargo run --release -- reproduce --quiet --out "$out"
for f in adaptive-ladybug-configuration adaptive-basic-configuration adaptive-persistent-excitation explored-area; do
  cp "$out/figures/$f.png" "docs/figures/$f.png"
done
rm -rf "$out"
echo "docs/figures updated"
