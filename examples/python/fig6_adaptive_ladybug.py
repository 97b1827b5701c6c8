"""Reproduce the paper's Fig. 6(a), 6(c), 6(e) (Schwager et al., ICRA 2008, sec. IV-B):
the adaptive ladybug controller's initial configuration, robot trajectories and final
configuration, with the Gaussian centres of phi marked by red x's, from the built-in
scenario `adaptive-ladybug` (the same run as `ladybug run adaptive-ladybug`).

    python examples/python/fig6_adaptive_ladybug.py [--duration T] [--out fig6.png]

matplotlib is optional: without it the script prints the run's summary only.
"""

import argparse

import numpy as np

import ladybug_coverage as lc


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=None, help="simulated time (default: the scenario's, 100)")
    ap.add_argument("--out", default="fig6.png", help="image to write (needs matplotlib)")
    args = ap.parse_args()

    sim = lc.Simulation("adaptive-ladybug", duration=args.duration)
    out = sim.run()
    traj = out["trajectories"]  # (records, n, 2): p_i(t) at out["time"]
    # The true a = [a_min, 100, a_min, ..., a_min, 100] over K = [1, 3 x 3 Gaussians]
    # (sec. IV-B): the weighted Gaussians are the first and the last of the grid.
    centres = lc.BasisNetwork.paper().centres[[0, -1]]
    start, end = lc.voronoi(traj[0]), lc.voronoi(traj[-1])
    print(
        f"t = {out['time'][-1]:.2f}: H {out['cost'][0]:.4g} -> {out['cost'][-1]:.4g}, "
        f"V {out['lyapunov'][0]:.4g} -> {out['lyapunov'][-1]:.4g}, "
        f"mean |e| {out['mean_true_error'][-1]:.3g}, robots with PE {out['pe_robots'][-1]}/{sim.robots}"
    )
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure written")
        return

    fig, axes = plt.subplots(1, 3, figsize=(12, 4.2))
    titles = ["(a) initial configuration", "(c) trajectories", "(e) final configuration"]
    for ax, title in zip(axes, titles):
        ax.plot(*np.vstack([sim.region, sim.region[:1]]).T, "k-", lw=1)
        ax.plot(centres[:, 0], centres[:, 1], "rx", ms=10, mew=2)
        ax.set_title(title)
        ax.set_aspect("equal")
        ax.set_xlim(-0.02, 1.02)
        ax.set_ylim(-0.02, 1.02)
    for ax, part in ((axes[0], start), (axes[2], end)):
        for cell in part.cells:
            ax.fill(cell[:, 0], cell[:, 1], fill=False, ec="0.5", lw=0.8)
        ax.plot(part.generators[:, 0], part.generators[:, 1], "ko", ms=4)
    for i in range(sim.robots):
        axes[1].plot(traj[:, i, 0], traj[:, i, 1], lw=0.6)
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
