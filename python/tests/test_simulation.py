"""Simulation against the `ladybug` program: the same scenario, seed and overrides give
bit-identical trajectories and metrics. The CSV files are written with Rust's `{}` and
`{:e}` for f64, the shortest representation that round-trips, so parsing them with
float() recovers the exact bits and the comparison is exact (==), not at a precision."""

import csv
import math
import subprocess

import numpy as np
import pytest

import ladybug_coverage as lc

CASES = [
    ("nonadaptive-ladybug", dict(duration=2.0), ["--duration", "2"]),
    ("nonadaptive-ladybug", dict(duration=1.0, robots=30, seed=5), ["--duration", "1", "--robots", "30", "--seed", "5"]),
    ("adaptive-ladybug", dict(duration=0.5), ["--duration", "0.5"]),
    ("adaptive-basic", dict(duration=0.3, integrator="euler"), ["--duration", "0.3", "--integrator", "euler"]),
]


def ladybug_run(bin_, scenario, args, out):
    subprocess.run(
        [str(bin_), "run", scenario, "--quiet", "--out", str(out), *args],
        check=True,
        capture_output=True,
    )
    with open(out / "trajectories.csv") as f:
        rows = list(csv.DictReader(f))
    with open(out / "metrics.csv") as f:
        metrics = list(csv.DictReader(f))
    return rows, metrics


@pytest.mark.parametrize("scenario,kwargs,args", CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_trajectories_bit_identical_to_ladybug_run(ladybug_bin, tmp_path, scenario, kwargs, args):
    rows, metrics = ladybug_run(ladybug_bin, scenario, args, tmp_path / "out")
    sim = lc.Simulation(scenario, **kwargs)
    got = sim.run()
    n = sim.robots
    traj = got["trajectories"]
    assert traj.shape == (len(metrics), n, 2)
    assert len(rows) == len(metrics) * n
    for idx, r in enumerate(rows):
        k, i = divmod(idx, n)
        assert int(r["robot"]) == i
        assert float(r["time"]) == got["time"][k]
        assert float(r["x"]) == traj[k, i, 0] and float(r["y"]) == traj[k, i, 1], (k, i)
    columns = ["cost", "mean_true_error", "min_explored_fraction"]
    if sim.adaptive:
        columns += ["lyapunov", "mean_estimated_error", "min_pe_eigenvalue", "mean_parameter_error"]
    for k, m in enumerate(metrics):
        assert float(m["time"]) == got["time"][k]
        for c in columns:
            assert float(m[c]) == got[c][k], (k, c)
        if sim.adaptive:
            assert int(m["pe_robots"]) == got["pe_robots"][k]
            assert got["pe_eigenvalues"][k].min() == got["min_pe_eigenvalue"][k]
        else:
            assert m["lyapunov"] == ""
    np.testing.assert_array_equal(sim.positions, traj[-1])


def test_scenario_file_and_stepping(ladybug_bin, tmp_path):
    # A TOML file (the CLI's format), and stepping by hand = run().
    text = lc.scenario_toml("nonadaptive-ladybug")
    path = tmp_path / "mine.toml"
    path.write_text(text.replace("duration = 30.0", "duration = 0.7"))
    rows, _ = ladybug_run(ladybug_bin, str(path), [], tmp_path / "out")
    sim = lc.Simulation(str(path))
    assert sim.duration == pytest.approx(0.7)
    steps = round(sim.duration / sim.dt)
    sim.step(steps)
    last = [(float(r["x"]), float(r["y"])) for r in rows[-sim.robots :]]
    assert [tuple(p) for p in sim.positions.tolist()] == last
    assert sim.steps == steps
    assert sim.time == float(rows[-1]["time"])
    m = sim.metrics()
    assert set(m) == {"time", "cost", "mean_true_error", "min_explored_fraction"}


def test_metrics_of_learned_density():
    sim = lc.Simulation("adaptive-ladybug", duration=0.2)
    m = sim.metrics()
    assert m["pe_eigenvalues"].shape == (sim.robots,)
    assert m["min_pe_eigenvalue"] == m["pe_eigenvalues"].min()
    assert m["lyapunov"] > 0 and m["mean_parameter_error"] > 0
    before = m["cost"]
    sim.step(20)
    assert sim.time == pytest.approx(20 * sim.dt)
    assert math.isfinite(sim.metrics()["cost"]) and sim.metrics()["cost"] != before


def test_scenarios_listing():
    names = lc.scenarios()
    assert names == ["nonadaptive-basic", "nonadaptive-ladybug", "adaptive-basic", "adaptive-ladybug"]
    for name in names:
        assert f'name = "{name}"' in lc.scenario_toml(name)
