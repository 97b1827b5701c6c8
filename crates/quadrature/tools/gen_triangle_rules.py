#!/usr/bin/env python3
"""Generate crates/quadrature/src/triangle_tables.rs from FEniCS basix.

Source: the Xiao--Gimbutas symmetric triangle rules (H. Xiao and
Z. Gimbutas, "A numerical algorithm for the construction of efficient
quadrature rules in two and higher dimensions", Computers & Mathematics with
Applications 59 (2010) 663-676), as tabulated in FEniCS basix (MIT licence),
obtained with ``basix.make_quadrature(basix.CellType.triangle, d,
rule=basix.QuadratureType.xiao_gimbutas)``.

What the script does, per degree d = 1..30:

1. Takes basix's points/weights (reference triangle (0,0), (1,0), (0,1),
   weights summing to 1/2) and rescales the weights to sum to 1.
2. Checks weights > 0 and points strictly inside the triangle; a rule that
   fails is reported and excluded (none does with basix 0.11.0).
3. Splits the points into S3 symmetry orbits (centroid, 3-point orbits
   (a, a, 1-2a), 6-point orbits (a, b, 1-a-b) in barycentric coordinates).
4. Measures the exactness residual of the float64 data exactly (mpmath,
   ``DPS`` digits): max over monomials x^i y^j, i+j <= d, of
   |Q(f) - I(f)| / I(f), with I(f) = 2 i! j! / (i+j+2)!.
5. Polishes the orbit parameters (weights and barycentric coordinates) with
   Newton/Gauss-Newton iterations on all the moment equations of degree <= d
   (or of the rule's true degree, if basix's rule is exact beyond d: its
   degree-3 rule is its degree-4 rule):
   residuals and the Jacobian are evaluated in mpmath, the (tiny) correction
   is solved for with numpy's float64 least squares (min-norm, so it stays at
   the basix solution when the parametrisation has a null space), repeated
   until the relative residual is below 1e-25.  Symmetry holds by
   construction.  The polished parameters must lie within 1e-12 of basix's,
   i.e. it is the same rule, just correctly rounded.
6. Rounds the polished values to float64 (correct rounding), re-measures the
   residual as in 4, and keeps the polished rule only if its residual is
   strictly smaller than basix's; otherwise basix's raw values are kept.
7. Emits Rust with floats printed by ``repr(float)`` (shortest round-trip
   representation, which Rust parses to the same double).

Run it as described in crates/quadrature/tools/README.md; it runs
``rustfmt --edition 2024`` on the output (unless --no-rustfmt).
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import basix
import mpmath as mp
import numpy as np

DPS = 60
MAX_DEGREE = 30
TOL_ORBIT = 1e-12  # points of one orbit agree to this (basix data is ~1e-16)
MAX_POLISH_SHIFT = 1e-12  # polished parameters must stay this close to basix
NEWTON_TARGET = mp.mpf("1e-25")
NEWTON_MAX_IT = 10
TRUE_DEGREE_TOL = 1e-12  # a rule "is exact" at a degree if its residual is below this

mp.mp.dps = DPS


def monomials(d: int) -> list[tuple[int, int]]:
    return [(i, n - i) for n in range(d + 1) for i in range(n + 1)]


def exact_moment(i: int, j: int) -> mp.mpf:
    """2 i! j! / (i+j+2)!: integral of x^i y^j over the reference triangle / area."""
    q = Fraction(2 * math.factorial(i) * math.factorial(j), math.factorial(i + j + 2))
    return mp.mpf(q.numerator) / q.denominator


def residual_of(points, weights, d: int) -> mp.mpf:
    """Max relative moment error of a rule, in mpmath (inputs converted exactly)."""
    pts = [(mp.mpf(float(x)), mp.mpf(float(y))) for x, y in points]
    wts = [mp.mpf(float(w)) for w in weights]
    return max(abs(v) for v in moment_residuals(pts, wts, d))


def moment_residuals(pts, wts, d: int) -> list[mp.mpf]:
    pw = [([x**k for k in range(d + 1)], [y**k for k in range(d + 1)]) for x, y in pts]
    out = []
    for i, j in monomials(d):
        q = mp.fsum(w * px[i] * py[j] for w, (px, py) in zip(wts, pw))
        e = exact_moment(i, j)
        out.append((q - e) / e)
    return out


# ---------------------------------------------------------------- orbits


class Orbit:
    """One S3 orbit: kind 1 (centroid), 3 ((a,a,1-2a)) or 6 ((a,b,1-a-b))."""

    def __init__(self, kind: int, params: list[mp.mpf]):
        self.kind = kind
        self.params = params  # [w] | [w, a] | [w, a, b]

    def expand(self, params=None):
        """Points (xi, eta) and per-point weights of the orbit."""
        p = self.params if params is None else params
        w = p[0]
        if self.kind == 1:
            t = mp.mpf(1) / 3
            return [(t, t)], [w]
        if self.kind == 3:
            a = p[1]
            c = 1 - 2 * a
            return [(a, a), (a, c), (c, a)], [w] * 3
        a, b = p[1], p[2]
        c = 1 - a - b
        return [(a, b), (b, a), (a, c), (c, a), (b, c), (c, b)], [w] * 6


def find_orbits(x: np.ndarray, w: np.ndarray) -> list[tuple[Orbit, list[int]]]:
    """Group the rule's points into S3 orbits; returns (orbit, point indices)."""
    n = len(w)
    bary = [sorted([1.0 - p[0] - p[1], p[0], p[1]]) for p in x]
    used = [False] * n
    out = []
    for i in range(n):
        if used[i]:
            continue
        grp = [
            j
            for j in range(n)
            if not used[j] and max(abs(bary[j][k] - bary[i][k]) for k in range(3)) < TOL_ORBIT
        ]
        for j in grp:
            used[j] = True
        s = bary[i]
        wt = mp.mpf(float(np.mean([w[j] for j in grp])))
        eq01 = abs(s[0] - s[1]) < TOL_ORBIT
        eq12 = abs(s[1] - s[2]) < TOL_ORBIT
        if eq01 and eq12:
            kind, params = 1, [wt]
        elif eq01:
            kind, params = 3, [wt, mp.mpf(s[0])]
        elif eq12:
            kind, params = 3, [wt, mp.mpf(s[2])]
        else:
            kind, params = 6, [wt, mp.mpf(s[0]), mp.mpf(s[1])]
        if len(grp) != kind:
            raise SystemExit(f"orbit of kind {kind} has {len(grp)} points: not S3-symmetric")
        if max(abs(float(w[j]) - float(wt)) for j in grp) > TOL_ORBIT:
            raise SystemExit("weights within an orbit differ")
        orbit = Orbit(kind, params)
        # order the indices like orbit.expand() so the polished points map back
        exp_pts, _ = orbit.expand()
        ordered = []
        for px, py in exp_pts:
            k = min(grp, key=lambda j: abs(x[j][0] - float(px)) + abs(x[j][1] - float(py)))
            if abs(x[k][0] - float(px)) + abs(x[k][1] - float(py)) > TOL_ORBIT or k in ordered:
                raise SystemExit("could not match orbit points")
            ordered.append(k)
        out.append((orbit, ordered))
    return out


def orbit_moments(orbit: Orbit, params, d: int) -> list[mp.mpf]:
    pts, wts = orbit.expand(params)
    pw = [([x**k for k in range(d + 1)], [y**k for k in range(d + 1)]) for x, y in pts]
    return [mp.fsum(w * px[i] * py[j] for w, (px, py) in zip(wts, pw)) for i, j in monomials(d)]


def polish(orbits: list[Orbit], d: int):
    """Newton on the moment equations, in place; returns the residual history."""
    mons = monomials(d)
    exact = [exact_moment(i, j) for i, j in mons]
    h = mp.mpf(10) ** (-(DPS // 2 - 5))
    history = []
    for _ in range(NEWTON_MAX_IT + 1):
        contrib = [orbit_moments(o, o.params, d) for o in orbits]
        res = [(mp.fsum(c[m] for c in contrib) - exact[m]) / exact[m] for m in range(len(mons))]
        rmax = max(abs(r) for r in res)
        history.append(rmax)
        if rmax < NEWTON_TARGET or len(history) > NEWTON_MAX_IT:
            break
        cols = []
        for o, c0 in zip(orbits, contrib):
            for k in range(len(o.params)):
                q = list(o.params)
                q[k] += h
                c1 = orbit_moments(o, q, d)
                cols.append([float((c1[m] - c0[m]) / h / exact[m]) for m in range(len(mons))])
        jac = np.array(cols).T
        step = np.linalg.lstsq(jac, -np.array([float(r) for r in res]), rcond=None)[0]
        k = 0
        for o in orbits:
            for p in range(len(o.params)):
                o.params[p] += mp.mpf(float(step[k]))
                k += 1
    return history


# ---------------------------------------------------------------- main


def fmt(v: float) -> str:
    """Shortest round-trip float literal that Rust parses as f64."""
    s = repr(float(v))
    if not math.isfinite(v):
        raise ValueError(s)
    if "e" in s:
        mant, ex = s.split("e")
        s = f"{mant}e{int(ex)}"
    elif "." not in s:
        s += ".0"
    assert float(s) == float(v)
    return s


def build(degree: int, log):
    x, w = basix.make_quadrature(
        basix.CellType.triangle, degree, rule=basix.QuadratureType.xiao_gimbutas
    )
    x = np.asarray(x, dtype=np.float64)
    w = 2.0 * np.asarray(w, dtype=np.float64)  # exact scaling by 2
    bad = []
    if np.any(w <= 0):
        bad.append("non-positive weight")
    if np.any(x[:, 0] <= 0) or np.any(x[:, 1] <= 0) or np.any(x[:, 0] + x[:, 1] >= 1):
        bad.append("point on or outside the boundary")
    if bad:
        log(f"degree {degree}: EXCLUDED ({', '.join(bad)})")
        return None
    raw_res = residual_of(x, w, degree)
    # The true degree of basix's rule (e.g. its degree-3 rule is its 6-point
    # degree-4 rule): polish against all the moments the rule really matches.
    true_degree = degree
    while residual_of(x, w, true_degree + 1) < TRUE_DEGREE_TOL:
        true_degree += 1
    orbits_idx = find_orbits(x, w)
    orbits = [o for o, _ in orbits_idx]
    init = [[float(p) for p in o.params] for o in orbits]
    history = polish(orbits, true_degree)
    shift = max(abs(float(p) - q) for o, i0 in zip(orbits, init) for p, q in zip(o.params, i0))
    if shift > MAX_POLISH_SHIFT:
        raise SystemExit(f"degree {degree}: polishing moved parameters by {shift:.3g}")
    px = np.empty_like(x)
    pw = np.empty_like(w)
    for o, idx in orbits_idx:
        pts, wts = o.expand()
        for k, (pp, ww) in zip(idx, zip(pts, wts)):
            px[k] = [float(pp[0]), float(pp[1])]
            pw[k] = float(ww)
    pol_ok = (
        np.all(pw > 0)
        and np.all(px[:, 0] > 0)
        and np.all(px[:, 1] > 0)
        and np.all(px[:, 0] + px[:, 1] < 1)
    )
    pol_res = residual_of(px, pw, degree) if pol_ok else mp.inf
    polished = pol_res < raw_res
    fx, fw = (px, pw) if polished else (x, w)
    ulps = max(
        np.max(np.abs(px - x) / np.spacing(np.abs(x))),
        np.max(np.abs(pw - w) / np.spacing(w)),
    )
    abs_change = max(np.max(np.abs(px - x)), np.max(np.abs(pw - w)))
    kinds = [o.kind for o in orbits]
    info = dict(
        degree=degree,
        n=len(w),
        orbits=(kinds.count(1), kinds.count(3), kinds.count(6)),
        raw=float(raw_res),
        pol=float(pol_res),
        polished=polished,
        true_degree=true_degree,
        abs_change=float(abs_change),
        newton=[float(r) for r in history],
        ulps=float(ulps),
        minbary=float(min(fx[:, 0].min(), fx[:, 1].min(), (1 - fx[:, 0] - fx[:, 1]).min())),
        minw=float(fw.min()),
        wsum_err=float(abs(math.fsum(fw) - 1.0)),
    )
    log(
        f"degree {degree:2d}: {len(w):3d} pts, orbits(1,3,6)={info['orbits']}, "
        f"exact to {true_degree}, newton {float(history[0]):.1e}->{float(history[-1]):.1e} "
        f"in {len(history) - 1} it, max change {ulps:.0f} ulp / {abs_change:.1e}, "
        f"residual basix {float(raw_res):.2e} polished {float(pol_res):.2e} -> "
        f"{'polished' if polished else 'basix raw'}"
    )
    return info, fx, fw


def emit(rules, out: Path):
    lines = []
    a = lines.append
    a("//! Xiao–Gimbutas symmetric quadrature rules on the reference triangle.")
    a("//!")
    a("//! GENERATED by `crates/quadrature/tools/gen_triangle_rules.py` -- DO NOT EDIT.")
    a("//! Regenerate as described in `crates/quadrature/tools/README.md`.")
    a("//!")
    a(f"//! Source: basix {basix.__version__} of the `FEniCS` project (MIT licence),")
    a("//! `basix.make_quadrature(CellType.triangle, d, rule=QuadratureType.xiao_gimbutas)`,")
    a("//! which tabulates the rules of H. Xiao and Z. Gimbutas, \"A numerical algorithm")
    a("//! for the construction of efficient quadrature rules in two and higher")
    a("//! dimensions\", Computers & Mathematics with Applications 59 (2010) 663–676.")
    a(
        f"//! Generated with numpy {np.__version__}, mpmath {mp.__version__}, "
        f"Python {sys.version.split()[0]}."
    )
    a("//!")
    a("//! Weights are basix's times 2, so that they sum to 1. Each rule was also")
    a("//! polished: Newton iterations on its moment equations in mpmath (S3 symmetry")
    a("//! kept by construction), then correctly rounded to f64; the polished values")
    a("//! are used where they lower the exactness residual (column `used`), basix's")
    a("//! otherwise. `change` is the largest difference between the polished and")
    a("//! basix's values (absolute, and in units of the last place of each value).")
    a("//! `residual` is the largest relative error |Q(m) - I(m)| / I(m) over the")
    a("//! monomials m of degree <= d, evaluated exactly (mpmath) from the f64 values.")
    a("//! All weights are positive and all points interior; `min bary` is the smallest")
    a("//! barycentric coordinate of any point.")
    a("//!")
    a("//! | degree | points | residual (basix) | residual (polished) | used | change | min bary |")
    a("//! |---:|---:|---:|---:|:---|---:|---:|")
    for info, _, _ in rules:
        a(
            f"//! | {info['degree']} | {info['n']} | {info['raw']:.1e} | {info['pol']:.1e} | "
            f"{'polished' if info['polished'] else 'basix'} | "
            f"{info['abs_change']:.0e} ({info['ulps']:.0f} ulp) | {info['minbary']:.2e} |"
        )
    higher = [i for i, _, _ in rules if i["true_degree"] > i["degree"]]
    if higher:
        a("//!")
        for i in higher:
            a(
                f"//! Note: basix's degree-{i['degree']} rule is exact to degree "
                f"{i['true_degree']} ({i['n']} points); it is listed as given."
            )
    a("")
    a('#![allow(clippy::unreadable_literal, reason = "generated shortest round-trip floats")]')
    a("")
    a("/// A symmetric quadrature rule on the reference triangle (0,0), (1,0), (0,1).")
    a("#[derive(Debug, Clone, Copy)]")
    a("pub struct TriangleRule {")
    a("    /// Polynomial degree integrated exactly.")
    a("    pub degree: u32,")
    a("    /// Points as reference coordinates (xi, eta).")
    a("    pub points: &'static [[f64; 2]],")
    a("    /// Weights, summing to 1 (fractions of the triangle's area).")
    a("    pub weights: &'static [f64],")
    a("}")
    a("")
    a("/// All rules, ordered by degree (degree d at index d - 1 when none is missing).")
    a("pub static XIAO_GIMBUTAS: &[TriangleRule] = &[")
    for info, fx, fw in rules:
        a("    TriangleRule {")
        a(f"        degree: {info['degree']},")
        a("        points: &[")
        for p in fx:
            a(f"            [{fmt(p[0])}, {fmt(p[1])}],")
        a("        ],")
        a("        weights: &[")
        for v in fw:
            a(f"            {fmt(v)},")
        a("        ],")
        a("    },")
    a("];")
    a("")
    a("/// The rule of exactly this degree, if tabulated.")
    a("#[must_use]")
    a("pub fn xiao_gimbutas(degree: u32) -> Option<&'static TriangleRule> {")
    a("    XIAO_GIMBUTAS.iter().find(|r| r.degree == degree)")
    a("}")
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")


def main():
    here = Path(__file__).resolve().parent
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=here.parent / "src" / "triangle_tables.rs")
    ap.add_argument("--max-degree", type=int, default=MAX_DEGREE)
    ap.add_argument(
        "--no-rustfmt", action="store_true", help="do not run `rustfmt --edition 2024` on the output"
    )
    args = ap.parse_args()

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    log(f"basix {basix.__version__}, numpy {np.__version__}, mpmath {mp.__version__}")
    rules = []
    for d in range(1, args.max_degree + 1):
        try:
            r = build(d, log)
        except RuntimeError as e:  # basix: "not implemented for this order"
            log(f"degree {d}: not provided by basix ({e})")
            continue
        if r is not None:
            rules.append(r)
    emit(rules, args.out)
    if not args.no_rustfmt:
        subprocess.run(["rustfmt", "--edition", "2024", str(args.out)], check=True)
    log(f"wrote {args.out} ({len(rules)} rules)")


if __name__ == "__main__":
    main()
