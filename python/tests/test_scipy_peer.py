"""The package's cells at scale against an independent implementation: the numpy/scipy
peer of docs/performance.md ("Against public peers", benches/peers/numpy_coverage.py):
scipy's (qhull's) Voronoi diagram of the robots and their mirror images in Q's sides,
each cell a fan integrated by the collapsed 7 x 7 Gauss-Legendre rule. Nothing of it is
shared with the library (Delaunay with exact predicates, Xiao-Gimbutas rules chosen per
cell), so agreement on 1000 and 5000 robots checks the partition and the rule together
where the brute-force oracle (test_coverage.py, 25 robots) is too slow to go."""

import sys

import numpy as np
import pytest

import ladybug_coverage as lc
from conftest import ROOT

pytest.importorskip("scipy", reason="the peer needs scipy (CI installs it)")
sys.path.insert(0, str(ROOT / "benches" / "peers"))
import numpy_coverage as peer  # noqa: E402


@pytest.mark.parametrize("n,seed", [(1000, 5), (5000, 6)])
def test_masses_and_centroids_agree_with_the_scipy_peer(n, seed):
    p, _ = peer.start(n, seed)
    mass, centroid = peer.mass_and_centroid(p, peer.collapsed_rule(7))
    out = lc.coverage(p, lc.GaussianMixture.paper())
    # Each cell's size (largest vertex distance) from the package's own cells.
    cells = lc.voronoi(p).cells
    size = np.array([np.max(np.linalg.norm(c[:, None] - c[None], axis=2)) for c in cells])
    # The library's contract at its default tolerance (rule "auto", 1e-10): the mass to
    # 1e-10 relative, the centroid to 1e-10 of the cell's size. The peer's own error is far
    # below (degree 13 per variable on cells of size <= 0.1 against sigma = 0.18, and qhull's
    # vertices to rounding): measured 1.5e-12 of the size at n = 1000, and its M = 6 and
    # M = 7 agree to rounding. So the bound is the library's own, not widened.
    np.testing.assert_array_less(np.abs(out["mass"] - mass), 1e-10 * mass)
    err = np.linalg.norm(out["centroid"] - centroid, axis=1)
    assert np.all(err <= 1e-10 * size), (err / size).max()
