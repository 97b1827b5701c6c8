"""An independent numpy/scipy implementation of the paper's non-adaptive ladybug law, the
peer of issue 11's table: what a numpy user of the field would write, vectorised.

Schwager, Bullo, Skelly, Rus (ICRA 2008), sec. III: n robots in the unit square Q, the
known density of eq. 11 (two Gaussians, weight 100, sigma 0.18, at (1/6, 1/6) and
(5/6, 5/6), each w / (sigma sqrt(2 pi)) exp(-|q - mu|^2 / (2 sigma^2))), the bounded Voronoi
cells, their mass and centroid (eq. 2-3), the law u_i = K_i e_i with
K_i = [[k, -f_i], [f_i, k]] (eq. 7), f_i = +-f with a random sign and 0 on the boundary or
where the step would leave Q (eq. 10), Euler steps of dt.

Nothing here comes from ladybug: the cells are scipy's Voronoi diagram of the robots and
their mirror images in Q's four sides (the usual way to bound it by a box), each cell a fan
of triangles from its first vertex, each triangle integrated by the collapsed (Duffy)
M x M Gauss-Legendre rule (exact for polynomials of degree 2M - 1 in each variable of the
square; M = 7 by default, the "7 x 7 grid rule").

    python numpy_coverage.py time N STEPS [M]     # seconds for STEPS steps from seeded starts
    python numpy_coverage.py centroids N SEED [M] # JSON: positions and centroids of one config
"""

import json
import sys
import time

import numpy as np
from scipy.spatial import Voronoi

SIGMA = 0.18
WEIGHT = 100.0
MEANS = np.array([[1.0 / 6.0, 1.0 / 6.0], [5.0 / 6.0, 5.0 / 6.0]])
K_GAIN, F_GAIN, DT = 1.0, 10.0, 0.01
BOUNDARY = 1e-9


def collapsed_rule(m):
    """Points (xi, eta) and weights of the M x M collapsed Gauss-Legendre rule on the
    reference triangle (0,0), (1,0), (0,1): (u, v) in [0, 1]^2 -> (u, v (1 - u)),
    Jacobian (1 - u); the weights sum to its area 1/2."""
    x, w = np.polynomial.legendre.leggauss(m)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    u, v = np.meshgrid(x, x, indexing="ij")
    wu, wv = np.meshgrid(w, w, indexing="ij")
    return u.ravel(), (v * (1.0 - u)).ravel(), (wu * wv * (1.0 - u)).ravel()


def density(x, y):
    """phi at arrays of points (eq. 11)."""
    norm = WEIGHT / (SIGMA * np.sqrt(2.0 * np.pi))
    c = -0.5 / (SIGMA * SIGMA)
    out = np.zeros_like(x)
    for mx, my in MEANS:
        out += norm * np.exp(((x - mx) ** 2 + (y - my) ** 2) * c)
    return out


def cells(p):
    """Bounded Voronoi cells of the unit square: (vertices (V, 2), owner (V,), start (n+1,))
    with each cell's vertices counter-clockwise and contiguous."""
    n = len(p)
    mirrors = [p, p * [-1, 1], p * [1, -1], p * [-1, 1] + [2, 0], p * [1, -1] + [0, 2]]
    vor = Voronoi(np.concatenate(mirrors))
    regions = [vor.regions[r] for r in vor.point_region[:n]]
    counts = np.fromiter((len(r) for r in regions), dtype=np.int64, count=n)
    idx = np.fromiter((i for r in regions for i in r), dtype=np.int64, count=counts.sum())
    owner = np.repeat(np.arange(n), counts)
    v = np.clip(vor.vertices[idx], 0.0, 1.0)
    # Counter-clockwise about the vertices' mean, cell by cell (one lexsort for all).
    mean = np.zeros((n, 2))
    np.add.at(mean, owner, v)
    mean /= counts[:, None]
    angle = np.arctan2(v[:, 1] - mean[owner, 1], v[:, 0] - mean[owner, 0])
    order = np.lexsort((angle, owner))
    start = np.concatenate([[0], np.cumsum(counts)])
    return v[order], owner[order], start


def mass_and_centroid(p, rule):
    """Mass and centroid of every cell (eq. 2-3) by the fan and the collapsed rule."""
    xi, eta, w = rule
    v, owner, start = cells(p)
    counts = np.diff(start)
    tri_counts = counts - 2
    cell_of_tri = np.repeat(np.arange(len(p)), tri_counts)
    first = np.repeat(start[:-1], tri_counts)
    k = np.arange(tri_counts.sum()) - np.repeat(np.cumsum(tri_counts) - tri_counts, tri_counts)
    a, b, c = v[first], v[first + k + 1], v[first + k + 2]
    e1, e2 = b - a, c - a
    jac = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    qx = a[:, 0, None] + xi * e1[:, 0, None] + eta * e2[:, 0, None]
    qy = a[:, 1, None] + xi * e1[:, 1, None] + eta * e2[:, 1, None]
    phi = density(qx, qy) * w * jac[:, None]
    n = len(p)
    mass = np.bincount(cell_of_tri, phi.sum(axis=1), minlength=n)
    mx = np.bincount(cell_of_tri, (phi * qx).sum(axis=1), minlength=n)
    my = np.bincount(cell_of_tri, (phi * qy).sum(axis=1), minlength=n)
    return mass, np.stack([mx / mass, my / mass], axis=1)


def step(p, f, rule):
    """One Euler step of the ladybug law (eq. 7, 10)."""
    _, centroid = mass_and_centroid(p, rule)
    e = centroid - p
    boundary = np.min(np.concatenate([p, 1.0 - p], axis=1), axis=1) <= BOUNDARY

    def velocity(fi):
        return np.stack([K_GAIN * e[:, 0] - fi * e[:, 1], fi * e[:, 0] + K_GAIN * e[:, 1]], 1)

    fi = np.where(boundary, 0.0, f)
    trial = p + DT * velocity(fi)
    leaves = np.any((trial < 0.0) | (trial > 1.0), axis=1)
    fi = np.where(leaves, 0.0, fi)
    return np.clip(p + DT * velocity(fi), 0.0, 1.0)


def start(n, seed):
    rng = np.random.default_rng(seed)
    p = rng.uniform(0.0, 1.0, (n, 2))
    f = F_GAIN * rng.choice([-1.0, 1.0], n)
    return p, f


def main():
    what, n, arg = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    rule = collapsed_rule(int(sys.argv[4]) if len(sys.argv) > 4 else 7)
    if what == "time":
        p, f = start(n, 1)
        t = time.perf_counter()
        for _ in range(arg):
            p = step(p, f, rule)
        print(f"{time.perf_counter() - t:.6f}")
    elif what == "centroids":
        p, _ = start(n, arg)
        _, c = mass_and_centroid(p, rule)
        print(json.dumps({"positions": p.tolist(), "centroids": c.tolist()}))
    else:
        raise SystemExit(f"unknown command {what!r} (time, centroids)")


if __name__ == "__main__":
    main()
