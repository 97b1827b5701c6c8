"""Every kind of bad input raises LadybugError (a ValueError) naming the field; shapes are
checked exactly, never transposed; nothing crashes the interpreter."""

import numpy as np
import pytest

import ladybug_coverage as lc

P = np.array([[0.2, 0.3], [0.7, 0.6], [0.4, 0.9]])
PHI = lc.GaussianMixture.paper()


def raises(match, f, *args, **kwargs):
    with pytest.raises(lc.LadybugError, match=match) as e:
        f(*args, **kwargs)
    assert isinstance(e.value, ValueError)
    return e.value


def test_is_a_value_error():
    assert issubclass(lc.LadybugError, ValueError)


@pytest.mark.parametrize("f", [lc.voronoi, lambda p: lc.coverage(p, PHI)])
def test_positions(f):
    raises(r"positions\[1\] = \[NaN, 0.5\]: must be finite", f, [[0.1, 0.1], [np.nan, 0.5]])
    raises(r"positions\[0\] = \[inf", f, [[np.inf, 0.1]])
    raises(r"positions: expected shape \(n, 2\), got \(2, 3\) \(this looks like the transpose", f, P.T)
    raises(r"positions: expected shape \(n, 2\), got \(3, 3\)", f, np.zeros((3, 3)))
    raises(r"positions: expected shape \(n, 2\), got \(6,\)", f, P.ravel())
    raises(r"positions: expected shape \(n, 2\), got \(2, 3, 1\)", f, np.zeros((2, 3, 1)))
    raises(r"positions: 0 robots: must be at least 1 robot", f, np.zeros((0, 2)))
    raises(r"positions\[2\] = \[1.5, 0.5\]: must be inside the region", f, [[0.1, 0.1], [0.5, 0.5], [1.5, 0.5]])
    raises(r"positions\[0\] and positions\[1\].*distinct", f, [[0.5, 0.5], [0.5, 0.5]])
    raises(r"positions: not an array of numbers", f, [["a", "b"]])
    raises(r"positions: not an array of numbers", f, [[0.1, 0.2], [0.3]])


def test_region():
    raises(r"region: the polygon is not convex", lc.voronoi, P, [[0, 0], [1, 0], [0.5, 0.2], [1, 1], [0, 1]])
    raises(r"region: .*zero area", lc.voronoi, P, [[0, 0], [1, 1], [2, 2]])
    raises(r"region\[1\] = \[NaN", lc.voronoi, P, [[0, 0], [np.nan, 0], [1, 1]])
    raises(r"region: expected shape \(n, 2\)", lc.voronoi, P, [[0, 1, 1, 0], [0, 0, 1, 1]])
    raises(r"region: the polygon boundary intersects itself|region: the polygon is not convex", lc.voronoi, P, [[0, 0], [1, 1], [1, 0], [0, 1]])


def test_densities():
    raises(r"sigmas\[1\] = -0.1: must be positive", lc.GaussianMixture, [[0, 0], [1, 1]], [0.1, -0.1], [1, 1])
    raises(r"weights\[0\] = -1: must be non-negative", lc.GaussianMixture, [[0, 0]], [0.1], [-1.0])
    raises(r"weights: expected shape \(2,\), got \(3,\)", lc.GaussianMixture, [[0, 0], [1, 1]], [0.1, 0.1], [1, 1, 1])
    raises(r"offset = NaN", lc.GaussianMixture, [[0, 0]], [0.1], [1.0], offset=float("nan"))
    raises(r"means\[0\] = \[NaN", lc.GaussianMixture, [[np.nan, 0]], [0.1], [1.0])
    net = lc.BasisNetwork.paper()
    raises(r"a: expected shape \(10,\), got \(9,\)", net.density, np.ones(9), 0.1)
    raises(r"a\[3\] = 0.05: must be finite and at least a_min", net.density, np.r_[np.ones(3), 0.05, np.ones(6)], 0.1)
    raises(r"a_min = 0: must be positive", net.density, np.ones(10), 0.0)
    raises(r"a\[0\] = NaN", net.density, np.r_[np.nan, np.ones(9)], 0.1)
    raises(r"sigma = 0", lc.BasisNetwork, [[0.5, 0.5]], 0.0)
    raises(r"q: expected shape \(n, 2\), got \(2, 5\)", PHI, np.zeros((2, 5)))
    # A zero density (no Gaussians, no offset) has zero mass: a named quadrature error.
    raises(r"cell integrals of robot 0", lc.coverage, P, lc.GaussianMixture(np.zeros((0, 2)), [], []))


def test_python_density_checked():
    raises(r"density\(.*\) = -.*: must be positive and finite", lc.coverage, P, lambda q: q[:, 0] - 0.5)
    raises(r"density\(.*\) = NaN: must be positive and finite", lc.coverage, P, lambda q: np.full(len(q), np.nan))
    raises(r"density\(.*\) = inf", lc.coverage, P, lambda q: np.full(len(q), np.inf))
    raises(r"density: the callable returned shape \[.*\] for \d+ points", lc.coverage, P, lambda q: np.ones((len(q), 2)))
    raises(r"density: the callable returned shape", lc.coverage, P, lambda q: np.ones(len(q) + 1))
    raises(r"density: the callable's result is not numbers", lc.coverage, P, lambda q: ["x"] * len(q))
    raises(r"density: str: must be a GaussianMixture, a BasisDensity or a callable", lc.coverage, P, "phi")
    raises(r"density: a BasisNetwork is K\(q\), not φ", lc.coverage, P, lc.BasisNetwork.paper())

    def broken(q):
        raise ZeroDivisionError("user bug")

    # The callable's own exception is raised as it is (not hidden in a LadybugError).
    with pytest.raises(ZeroDivisionError, match="user bug"):
        lc.coverage(P, broken)


def test_rules():
    raises(r"rule = 31: a triangle rule's degree must be between 1 and 30", lc.coverage, P, PHI, rule=31)
    raises(r"rule = 0", lc.coverage, P, PHI, rule=0)
    raises(r"rule = \"fast\"", lc.coverage, P, PHI, rule="fast")
    raises(r"tolerance = -1: must be positive", lc.coverage, P, PHI, tolerance=-1.0)
    raises(r"tolerance = 0.001: only for rule='auto' or rule='adaptive'", lc.coverage, P, PHI, rule=8, tolerance=1e-3)
    raises(r"rule: must be", lc.coverage, P, PHI, rule=1.5)


def test_simulation(tmp_path):
    raises(r"nope: neither a scenario file nor a built-in scenario", lc.Simulation, "nope")
    raises(r"integrator.dt = 10: must be below the integrator's stability bound|integrator.dt = 10: must be dt k <= 1", lc.Simulation, "nonadaptive-ladybug", dt=10.0)
    raises(r"integrator.dt = -0.1: must be positive", lc.Simulation, "nonadaptive-ladybug", dt=-0.1)
    raises(r"integrator.duration = 0: must be positive", lc.Simulation, "nonadaptive-ladybug", duration=0.0)
    raises(r"robots = 0: must be at least 1 robot", lc.Simulation, "nonadaptive-ladybug", robots=0)
    raises(r"integrator = \"leapfrog\"", lc.Simulation, "nonadaptive-ladybug", integrator="leapfrog")
    raises(r"integrator.kind = semi-implicit-euler", lc.Simulation, "nonadaptive-ladybug", integrator="semi-implicit-euler")
    bad = tmp_path / "bad.toml"
    bad.write_text(lc.scenario_toml("nonadaptive-ladybug") + "\nspeed = 3\n")
    raises(r"bad.toml: cannot read scenario: line \d+, column \d+: unknown field `speed`", lc.Simulation, str(bad))
    neg = tmp_path / "neg.toml"
    neg.write_text(lc.scenario_toml("nonadaptive-ladybug").replace("k = 1.0", "k = -1.0"))
    raises(r"controller.k = -1: must be positive and finite", lc.Simulation, str(neg))
    raises(r"no built-in scenario named \"x\"", lc.scenario_toml, "x")
    sim = lc.Simulation("nonadaptive-ladybug", duration=0.2)
    raises(r"steps = -1: must be non-negative", sim.step, -1)
    raises(r"duration = -1: must be positive", sim.run, -1.0)
    raises(r"record_every = 0: must be at least 1", sim.run, None, 0)
    sim.step(0)
    assert sim.time == 0.0
