#!/usr/bin/env bash
# Issue 11's peers side by side on this machine (docs/performance.md, "Against public
# peers"): makes a virtual environment in target/peers-venv (numpy, scipy and
# CoverageControl from PyPI, pinned), then runs compare.py.
#
#   benches/peers/run.sh [N] [RUNS] [THREADS]      (defaults 1000 3 2)
#
# Needs a release build of the program: cargo build --release -p ladybug
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
n=${1:-1000} runs=${2:-3} threads=${3:-2}
venv="$root/target/peers-venv"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet numpy==2.4.6 scipy==1.17.1 coverage-control==1.3.1 \
    pyyaml==6.0.5 rich==15.0.0
fi
exec "$venv/bin/python" "$root/benches/peers/compare.py" "$root/target/release/ladybug" \
  "$n" "$runs" "$threads"
