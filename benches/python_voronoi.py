"""The Python package's `voronoi` (a partition from outside rayon's pool: the path a numpy
user takes), timed: `python benches/python_voronoi.py N REPS` prints the median seconds of
REPS calls on N seeded uniform robots in the unit square (numpy's default_rng(1)), after
one warm-up call. For two builds side by side, run it from two virtual environments
alternately (docs/performance.md, "A recompute enters the pool once")."""

import statistics
import sys
import time

import numpy as np

import ladybug_coverage as lc


def main():
    n, reps = int(sys.argv[1]), int(sys.argv[2])
    p = np.random.default_rng(1).uniform(0.0, 1.0, (n, 2))
    lc.voronoi(p)
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        lc.voronoi(p)
        times.append(time.perf_counter() - t)
    print(f"{statistics.median(times):.6f}")


if __name__ == "__main__":
    main()
