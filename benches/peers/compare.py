"""Issue 11's peer table on this machine: `ladybug run` per step against an independent
numpy/scipy implementation (numpy_coverage.py) and KumarRobotics CoverageControl's
ComputeVoronoiCells (coveragecontrol_voronoi.py), at n robots, side by side, alternately,
and each peer's centroids against `ladybug cells` on the same configuration. Run by
`benches/peers/run.sh` (which makes the virtual environment).

    python compare.py LADYBUG_BINARY N RUNS THREADS
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PY = sys.executable
DENSITY = {
    "kind": "gaussian-mixture",
    "offset": 0.0,
    "gaussians": [
        {"mean": [m, m], "sigma": 0.18, "weight": 100.0} for m in (1.0 / 6.0, 5.0 / 6.0)
    ],
}


def peer(script, *args, threads):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OPENBLAS_NUM_THREADS="1")
    out = subprocess.run(
        [PY, os.path.join(HERE, script), *map(str, args)],
        env=env, check=True, capture_output=True, text=True,
    )
    return out.stdout.strip().splitlines()[-1]


def ladybug_seconds(binary, scenario, n, duration, threads):
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        subprocess.run(
            [binary, "run", scenario, "--robots", str(n), "--dt", "0.01", "--duration",
             str(duration), "--quiet", "--out", out],
            env=env, check=True, capture_output=True,
        )
        return time.perf_counter() - t


def ladybug_step(binary, scenario, n, threads):
    """(time of 110 steps - time of 10 steps) / 100, seconds."""
    short = ladybug_seconds(binary, scenario, n, 0.1, threads)
    return (ladybug_seconds(binary, scenario, n, 1.1, threads) - short) / 100


def centroid_error(binary, config):
    """Largest distance of a peer's centroid from ladybug's, relative to the cell's
    diameter (ladybug's cells at its default tolerance, 1e-10 of the size): the largest
    and the median over the cells."""
    import numpy as np

    cfg = {"region": [[0, 0], [1, 0], [1, 1], [0, 1]], "positions": config["positions"],
           "density": DENSITY}
    out = subprocess.run([binary, "cells", "-", "--quiet"], input=json.dumps(cfg),
                         check=True, capture_output=True, text=True)
    cells = json.loads(out.stdout)["cells"]
    ref = np.array([c["centroid"] for c in cells])
    diam = np.array([
        np.max(np.linalg.norm(np.array(c["vertices"])[:, None] - np.array(c["vertices"])[None], axis=2))
        for c in cells
    ])
    err = np.linalg.norm(np.array(config["centroids"]) - ref, axis=1) / diam
    return float(np.max(err)), float(np.median(err))


def main():
    binary, n, runs, threads = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    rows = {"numpy M=7": [], "numpy M=5": [], "ladybug nonadaptive-ladybug": [],
            "ladybug nonadaptive-basic": [], "CoverageControl ComputeVoronoiCells": []}
    for _ in range(runs):
        for m in (7, 5):
            short = float(peer("numpy_coverage.py", "time", n, 10, m, threads=1))
            long = float(peer("numpy_coverage.py", "time", n, 110, m, threads=1))
            rows[f"numpy M={m}"].append((long - short) / 100)
        for s in ("nonadaptive-ladybug", "nonadaptive-basic"):
            rows[f"ladybug {s}"].append(ladybug_step(binary, s, n, threads))
        rows["CoverageControl ComputeVoronoiCells"].append(
            float(peer("coveragecontrol_voronoi.py", "time", n, 3, threads=threads)))
    med = {k: statistics.median(v) for k, v in rows.items()}
    print(f"n = {n}, {runs} runs alternately, ladybug and CoverageControl on {threads} threads,"
          " numpy on 1; ms per step (medians; each run's value in brackets)")
    for k, v in rows.items():
        print(f"  {k:38s} {med[k] * 1e3:10.2f}  [{' '.join(f'{x * 1e3:.2f}' for x in v)}]")
    known = med["ladybug nonadaptive-ladybug"]
    print(f"  numpy M=7 / ladybug nonadaptive-ladybug: {med['numpy M=7'] / known:.1f}x;"
          f" numpy M=5 / ladybug: {med['numpy M=5'] / known:.1f}x")
    print("  CoverageControl ComputeVoronoiCells / ladybug nonadaptive-basic: "
          f"{med['CoverageControl ComputeVoronoiCells'] / med['ladybug nonadaptive-basic']:.0f}x")
    for label, script, arg in (("numpy M=7", "numpy_coverage.py", 7),
                               ("numpy M=5", "numpy_coverage.py", 5),
                               ("CoverageControl", "coveragecontrol_voronoi.py", 256)):
        config = json.loads(peer(script, "centroids", n, 5, arg, threads=threads))
        worst, typical = centroid_error(binary, config)
        print(f"  centroid error / cell diameter, {label}: largest {worst:.1e}, median {typical:.1e}")
        # The numpy peer is timed as computing what ladybug computes: its cells (scipy's
        # Voronoi diagram) and its rule must agree with `ladybug cells` to the latter's
        # default tolerance, 1e-10 of the cell's size (M = 5 measured 3.8e-11, M = 7
        # 1.5e-12 at n = 1000; M = 4 is 6.2e-8 and would fail here).
        if label.startswith("numpy") and not worst <= 1e-10:
            raise SystemExit(f"{label} disagrees with ladybug cells: {worst:.1e} > 1e-10")


if __name__ == "__main__":
    main()
