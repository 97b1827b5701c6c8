"""coverage() against a high-order reference (conftest.reference_moments: 40 x 40
collapsed Gauss-Legendre per fan triangle) on brute-force cells."""

import numpy as np
import pytest

import ladybug_coverage as lc
from conftest import brute_cell, paper_phi, reference_moments

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def test_reference_rule_is_exact_for_polynomials():
    # The oracle itself: degree 2n - 2 exact; x^2 y over the unit square = 1/6.
    m, l, _ = reference_moments(SQUARE, np.zeros(2), lambda q: q[:, 0] ** 2 * q[:, 1], n=5)
    assert m == pytest.approx(1 / 6, rel=1e-14)
    assert l[0] == pytest.approx(1 / 8, rel=1e-14)


@pytest.mark.parametrize("seed", [4, 5])
def test_paper_density_masses_and_centroids(seed):
    rng = np.random.default_rng(seed)
    p = rng.random((25, 2))
    out = lc.coverage(p, lc.GaussianMixture.paper())
    assert out["mass"].shape == (25,) and out["centroid"].shape == (25, 2)
    assert out["error_estimate"].shape == (25,)
    total = 0.0
    for i in range(len(p)):
        cell = brute_cell(SQUARE, p, i)
        m, l, c = reference_moments(cell, p[i], paper_phi)
        # rule="auto" holds the mass to DEFAULT_TOLERANCE (1e-10) relative and the
        # centroid to 1e-10 of the cell's size (a-priori bound); the reference (degree-78
        # exact on an entire function of width 0.18 over cells of size <= 1) is far more
        # accurate; rounding is ~1e-15. So the bounds are the library's own.
        size = np.max(np.linalg.norm(cell[:, None] - cell[None], axis=2))
        assert abs(out["mass"][i] - m) <= 1e-10 * m
        np.testing.assert_allclose(out["centroid"][i], l / m, rtol=0, atol=1e-10 * size)
        np.testing.assert_allclose(out["moment"][i], l, rtol=0, atol=1e-10 * m * (1 + size))
        np.testing.assert_allclose(out["error"][i], l / m - p[i], rtol=0, atol=1e-10 * size)
        # The cost term is not what auto controls; its integrand is smoother than M's
        # times a quadratic: the same relative bound holds with margin in practice, and
        # 1e-9 leaves room for the quadratic factor without hiding a wrong formula.
        assert abs(out["cost"][i] - c) <= 1e-9 * c
        total += c
    assert out["total_cost"] == pytest.approx(total, rel=1e-9)


def test_python_callable_density_matches_builtin():
    p = np.array([[0.2, 0.3], [0.7, 0.6], [0.4, 0.9], [0.8, 0.1]])
    builtin = lc.coverage(p, lc.GaussianMixture.paper())
    calls = []

    def phi(q):
        assert q.shape[1] == 2 and q.dtype == np.float64
        calls.append(len(q))
        return paper_phi(q)

    mine = lc.coverage(p, phi)
    # A callable has no known length scale: "auto" is the adaptive rule at 1e-10 / 2,
    # relative per component, so both agree to ~1e-10 relative.
    np.testing.assert_allclose(mine["mass"], builtin["mass"], rtol=2e-10)
    np.testing.assert_allclose(mine["centroid"], builtin["centroid"], rtol=0, atol=2e-10)
    assert len(calls) > 0 and max(calls) <= 128  # batches of quadrature points


def test_basis_density_and_rules():
    net = lc.BasisNetwork.paper()
    a = np.full(10, 0.1)
    a[1] = a[9] = 100.0
    phi = net.density(a, 0.1)
    q = np.random.default_rng(0).random((7, 2))
    np.testing.assert_allclose(phi(q), net(q) @ a, rtol=1e-14)
    p = np.array([[0.2, 0.3], [0.7, 0.6], [0.4, 0.9]])
    ref = lc.coverage(p, phi, rule="adaptive", tolerance=1e-12)
    for rule in ["auto", 30]:
        out = lc.coverage(p, phi, rule=rule)
        np.testing.assert_allclose(out["mass"], ref["mass"], rtol=1e-9)
    # The paper's grid is first order at cell boundaries: a few per cent.
    grid = lc.coverage(p, phi, rule="paper-grid")
    np.testing.assert_allclose(grid["mass"], ref["mass"], rtol=0.1)
    assert "error_estimate" not in lc.coverage(p, phi, rule=8)


def test_constant_density_closed_form():
    # phi = 2 on the unit square: M = 2 |V_i|, C = the cell's centroid (Green's theorem).
    p = np.array([[0.25, 0.25], [0.75, 0.5]])
    out = lc.coverage(p, lc.GaussianMixture(np.zeros((0, 2)), [], [], offset=2.0), rule=1)
    part = lc.voronoi(p)
    np.testing.assert_allclose(out["mass"], 2 * part.areas, rtol=1e-14)
    for i, cell in enumerate(part.cells):
        x, y = cell[:, 0], cell[:, 1]
        cr = x * np.roll(y, -1) - np.roll(x, -1) * y
        a = cr.sum() / 2
        cx = ((x + np.roll(x, -1)) * cr).sum() / (6 * a)
        cy = ((y + np.roll(y, -1)) * cr).sum() / (6 * a)
        np.testing.assert_allclose(out["centroid"][i], [cx, cy], atol=1e-14)


def test_mixture_values_written_out():
    g = lc.GaussianMixture([[0.2, 0.3]], [0.1], [2.0], offset=0.5)
    q = np.array([[0.25, 0.35], [0.9, 0.1]])
    d2 = ((q - [0.2, 0.3]) ** 2).sum(axis=1)
    want = 0.5 + 2.0 / (0.1 * np.sqrt(2 * np.pi)) * np.exp(-d2 / 0.02)
    np.testing.assert_allclose(g(q), want, rtol=1e-14)
    np.testing.assert_allclose(lc.GaussianMixture.paper()(q), paper_phi(q), rtol=1e-14)
