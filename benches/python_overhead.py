"""The Python package's step against the library step (issue 11: the product path costs
at most 1.25x the library step), side by side, alternately, in one session:

    python benches/python_overhead.py KIND N S ROUNDS     # e.g. known 1000 50 5

with the package installed (`pip install .`) and the benches built (`cargo build
--release -p ladybug-benches --example product_overhead`). KIND is `known`
(`nonadaptive-ladybug`) or `learned` (`adaptive-ladybug`), `robots=N, dt=0.01`. Each round:
`Simulation.step(S)` timed after one warm-up step (numpy imported first: the package
imports it on its first array, about 0.1 s once per process), then `Simulation.run` of S
and 2S steps ((T(2S) - T(S)) / S per step, records every 10 steps as `ladybug run`), then
one round of `product_overhead KIND N S 1` (its library step and `ladybug run`'s product
per step). Prints the medians and the ratios to the library step.
"""

import os
import pathlib
import re
import statistics
import subprocess
import sys
import time

import numpy  # noqa: F401  (imported before timing; see above)

import ladybug_coverage as lc

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIO = {"known": "nonadaptive-ladybug", "learned": "adaptive-ladybug"}


def python_step(scenario, n, s):
    sim = lc.Simulation(scenario, robots=n, dt=0.01)
    sim.step(1)
    t = time.perf_counter()
    sim.step(s)
    return (time.perf_counter() - t) / s


def python_run(scenario, n, s):
    def whole(steps):
        sim = lc.Simulation(scenario, robots=n, dt=0.01)
        t = time.perf_counter()
        sim.run(duration=steps * 0.01)
        return time.perf_counter() - t

    short = whole(s)
    return (whole(2 * s) - short) / s


def library(kind, n, s):
    exe = ROOT / "target" / "release" / "examples" / "product_overhead"
    out = subprocess.run([str(exe), kind, str(n), str(s), "1"], check=True,
                         capture_output=True, text=True).stdout
    product = float(re.search(r"product ([0-9.]+) ms", out).group(1)) * 1e-3
    step = float(re.search(r"library step ([0-9.]+) ms", out).group(1)) * 1e-3
    return product, step


def main():
    kind, n, s, rounds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    scenario = SCENARIO[kind]
    rows = {"python step()": [], "python run()": [], "ladybug run (product)": [],
            "library step": []}
    for _ in range(rounds):
        rows["python step()"].append(python_step(scenario, n, s))
        rows["python run()"].append(python_run(scenario, n, s))
        product, step = library(kind, n, s)
        rows["ladybug run (product)"].append(product)
        rows["library step"].append(step)
    med = {k: statistics.median(v) for k, v in rows.items()}
    threads = os.environ.get("RAYON_NUM_THREADS", "all")
    print(f"{scenario} n = {n}, S = {s}, {rounds} rounds, RAYON_NUM_THREADS={threads};"
          " ms per step, medians [each round]")
    for k, v in rows.items():
        ratio = med[k] / med["library step"]
        print(f"  {k:24s} {med[k] * 1e3:8.3f}  ({ratio:.2f}x the library step)"
              f"  [{' '.join(f'{x * 1e3:.3f}' for x in v)}]")


if __name__ == "__main__":
    main()
