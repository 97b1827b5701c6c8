"""Shared oracles of the pytest suite: brute-force Voronoi cells by half-plane clipping and
a tensor Gauss-Legendre rule on triangles, both written here in numpy, independent of the
library (which triangulates, predicates exactly and integrates with Xiao-Gimbutas rules)."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def clip(poly, normal, offset):
    """Sutherland-Hodgman: the part of the convex polygon `poly` (k, 2) where
    normal . q <= offset."""
    out = []
    k = len(poly)
    for i in range(k):
        a, b = poly[i], poly[(i + 1) % k]
        da, db = normal @ a - offset, normal @ b - offset
        if da <= 0:
            out.append(a)
        if (da < 0 < db) or (db < 0 < da):
            t = da / (da - db)
            out.append(a + t * (b - a))
    return np.array(out).reshape(-1, 2)


def dedupe(poly, eps=1e-14):
    """Drop consecutive vertices closer than eps and vertices on a straight line."""
    pts = [p for i, p in enumerate(poly) if np.linalg.norm(p - poly[i - 1]) > eps]
    keep = []
    for i, p in enumerate(pts):
        a, b = pts[i - 1], pts[(i + 1) % len(pts)]
        cross = (p[0] - a[0]) * (b[1] - a[1]) - (p[1] - a[1]) * (b[0] - a[0])
        if abs(cross) > eps:
            keep.append(p)
    return np.array(keep)


def brute_cell(region, positions, i):
    """V_i = Q ∩ {q : (q - (p_i + p_j)/2) . (p_j - p_i) <= 0 for all j != i} (sec. II)."""
    cell = np.asarray(region, dtype=float)
    pi = positions[i]
    for j, pj in enumerate(positions):
        if j != i:
            normal = pj - pi
            cell = clip(cell, normal, normal @ (pi + pj) / 2)
    return dedupe(cell)


def shoelace(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


def gauss_triangle(a, b, c, n):
    """Points and weights of the collapsed (Duffy) n x n Gauss-Legendre rule on triangle
    abc: q = a + s (b - a) + s t (c - b), dq = s |det(b - a, c - b)| ds dt; exact for
    polynomials of degree 2n - 2 in q."""
    x, w = np.polynomial.legendre.leggauss(n)
    x, w = (x + 1) / 2, w / 2
    s, t = np.meshgrid(x, x, indexing="ij")
    ws = np.outer(w, w) * s
    det = abs((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]))
    q = a + s[..., None] * (b - a) + (s * t)[..., None] * (c - b)
    return q.reshape(-1, 2), (ws * det).ravel()


def reference_moments(cell, p, phi, n=40):
    """M, L, and the cost term of a convex cell (fan from vertex 0), each triangle by the
    n x n collapsed Gauss-Legendre rule."""
    mass, moment, cost = 0.0, np.zeros(2), 0.0
    for k in range(1, len(cell) - 1):
        q, w = gauss_triangle(cell[0], cell[k], cell[k + 1], n)
        f = phi(q) * w
        mass += f.sum()
        moment += (q * f[:, None]).sum(axis=0)
        cost += (0.5 * ((q - p) ** 2).sum(axis=1) * f).sum()
    return mass, moment, cost


def paper_phi(q):
    """Eq. 11 written out: two Gaussians, weight 100, sigma 0.18, at (1/6,1/6), (5/6,5/6)."""
    s = 0.18
    out = np.zeros(len(q))
    for mu in ([1 / 6, 1 / 6], [5 / 6, 5 / 6]):
        d2 = ((q - np.array(mu)) ** 2).sum(axis=1)
        out += 100 / (s * np.sqrt(2 * np.pi)) * np.exp(-d2 / (2 * s * s))
    return out


@pytest.fixture(scope="session")
def ladybug_bin():
    """The release `ladybug` program (LADYBUG_BIN, or target/release/ladybug, built if
    missing)."""
    env = os.environ.get("LADYBUG_BIN")
    path = pathlib.Path(env) if env else ROOT / "target" / "release" / "ladybug"
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--release", "--locked", "-p", "ladybug"],
            cwd=ROOT,
            check=True,
        )
    assert path.exists(), f"no ladybug binary at {path}"
    return path
