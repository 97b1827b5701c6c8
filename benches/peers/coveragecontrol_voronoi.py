"""KumarRobotics CoverageControl (PyPI `coverage-control` 1.3.1), the peer of issue 11's
table: its `CoverageSystem.ComputeVoronoiCells` (the Voronoi cells of n robots and each
cell's mass and centroid on the world's raster, pWorldMapSize x pWorldMapSize cells of
pResolution) for the density of eq. 11 scaled to the world's side, robots uniform.

The package's Python front imports torch for its learning parts; its C++ core does not
need it, so the imports are stubbed (nothing of torch is called). Its Gaussians are
truncated at pTruncationBND sigmas (default 2: the density is 0 in the middle of Q, where
its centroids then differ from the paper's); CC_TRUNCATION=8 in the environment sets it.

    python coveragecontrol_voronoi.py time N REPEATS [SIDE]       # median seconds of one call
    python coveragecontrol_voronoi.py centroids N SEED [SIDE]     # JSON, in unit-square units
"""

import json
import os
import sys
import time
import types


class _Stub(types.ModuleType):
    """A module whose every attribute is another stub (for type annotations at import)."""

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return _Stub(name)

    def __call__(self, *args, **kwargs):
        return _Stub("call")

    def __getitem__(self, key):
        return _Stub("item")

    def __or__(self, other):
        return self

    __ror__ = __or__


for _name in ("torch", "torch_geometric", "torchvision"):
    sys.modules.setdefault(_name, _Stub(_name))

import numpy as np  # noqa: E402
from coverage_control import core  # noqa: E402


def system(n, seed, side):
    params = core.Parameters()
    params.pWorldMapSize = side
    params.pNumRobots = n
    params.pTruncationBND = float(os.environ.get("CC_TRUNCATION", params.pTruncationBND))
    bnds = core.BNDVector(
        [
            core.BivariateNormalDistribution(np.array([[m * side], [m * side]]), 0.18 * side, 100.0)
            for m in (1.0 / 6.0, 5.0 / 6.0)
        ]
    )
    pts = np.random.default_rng(seed).uniform(0.0, 1.0, (n, 2))
    robots = core.PointVector([core.Point2(x * side, y * side) for x, y in pts])
    return core.CoverageSystem(params, bnds, robots), pts


def main():
    what, n, arg = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    side = int(sys.argv[4]) if len(sys.argv) > 4 else 256
    if what == "time":
        s, _ = system(n, 1, side)
        times = []
        for _ in range(arg):
            t = time.perf_counter()
            s.ComputeVoronoiCells()
            times.append(time.perf_counter() - t)
        print(f"{sorted(times)[len(times) // 2]:.6f}")
    elif what == "centroids":
        s, pts = system(n, arg, side)
        s.ComputeVoronoiCells()
        c = np.array([s.GetVoronoiCell(i).centroid for i in range(n)]) / side
        print(json.dumps({"positions": pts.tolist(), "centroids": c.tolist()}))
    else:
        raise SystemExit(f"unknown command {what!r} (time, centroids)")


if __name__ == "__main__":
    main()
