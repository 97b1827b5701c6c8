"""voronoi() against brute-force half-plane clipping (conftest.brute_cell)."""

import numpy as np
import pytest

import ladybug_coverage as lc
from conftest import brute_cell, shoelace

HEXAGON = np.array(
    [[np.cos(a), np.sin(a)] for a in np.linspace(0, 2 * np.pi, 7)[:-1]]
) * 0.5 + 0.5


def same_polygon(a, b, tol):
    """Same vertex set (any starting vertex), within tol."""
    if len(a) != len(b):
        return False
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return bool(np.all(d.min(axis=1) <= tol) and np.all(d.min(axis=0) <= tol))


def on_bisector(q, pi, pj, tol):
    n = pj - pi
    return abs((q - (pi + pj) / 2) @ n) <= tol * np.linalg.norm(n)


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("shape", ["square", "hexagon"])
def test_cells_equal_brute_force_clipping(seed, shape):
    rng = np.random.default_rng(seed)
    if shape == "square":
        region = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
        p = rng.random((40, 2))
        part = lc.voronoi(p)
    else:
        region = HEXAGON
        p = 0.5 + 0.3 * (rng.random((40, 2)) - 0.5)
        part = lc.voronoi(p, HEXAGON)
    assert len(part) == 40
    assert part.offsets.shape == (41,) and part.offsets[0] == 0
    assert part.vertices.shape == (part.offsets[-1], 2)
    for i in range(len(p)):
        cell = part.cells[i]
        flat = part.vertices[part.offsets[i] : part.offsets[i + 1]]
        np.testing.assert_array_equal(cell, flat)
        ref = brute_cell(region, p, i)
        # Cells are exact up to rounding of the bisector intersections: 1e-12 on O(1)
        # coordinates is ~5000 ulps, far above rounding, far below any real disagreement.
        assert same_polygon(cell, ref, 1e-12), (i, cell, ref)
        assert shoelace(cell) > 0, "counter-clockwise"
        assert part.areas[i] == pytest.approx(shoelace(ref), rel=1e-12)
        # Neighbours: j such that an edge of the reference cell lies on the bisector of i, j.
        nbrs = set()
        for k in range(len(ref)):
            a, b = ref[k], ref[(k + 1) % len(ref)]
            for j in range(len(p)):
                if j != i and on_bisector(a, p[i], p[j], 1e-12) and on_bisector(b, p[i], p[j], 1e-12):
                    nbrs.add(j)
        assert set(part.neighbors[i].tolist()) == nbrs
        # On the boundary: an edge of the reference cell lies on an edge of Q.
        touches = False
        for k in range(len(ref)):
            a, b = ref[k], ref[(k + 1) % len(ref)]
            for m in range(len(region)):
                u, v = region[m], region[(m + 1) % len(region)]
                t = (v - u) / np.linalg.norm(v - u)
                dist = lambda q: abs((q - u)[0] * t[1] - (q - u)[1] * t[0])
                if dist(a) <= 1e-12 and dist(b) <= 1e-12:
                    touches = True
        assert bool(part.on_boundary[i]) == touches
    assert part.areas.sum() == pytest.approx(abs(shoelace(region)), rel=1e-12)


def test_one_robot_owns_the_region():
    part = lc.voronoi([[0.3, 0.4]])
    assert part.areas[0] == pytest.approx(1.0, rel=1e-15)
    assert part.on_boundary.tolist() == [True]
    assert part.neighbors[0].size == 0


def test_array_likes_and_new_arrays():
    p = [[0.2, 0.3], [0.7, 0.6], [0.4, 0.9]]
    a = lc.voronoi(p)
    b = lc.voronoi(np.array(p, dtype=np.float32))  # converted to float64
    c = lc.voronoi(tuple(map(tuple, p)))
    for x, y in zip(a.cells, c.cells):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_allclose(a.areas, b.areas, rtol=1e-6)  # float32 input rounding
    # Every array out is a new array: writing to one leaves the partition unchanged.
    v = a.vertices
    v[:] = 0.0
    assert a.vertices.any()
