"""ladybug_coverage: multi-robot coverage control with ladybug exploration
(Schwager, Bullo, Skelly, Rus, ICRA 2008) from numpy.

The exact Voronoi cells of the robots in a convex region (``voronoi``), the
error-controlled cell integrals of the paper's eq. 1-4 (``coverage``), the
sensory functions of eq. 11-12 (``GaussianMixture``, ``BasisNetwork``) and the
paper's controllers stepped from Python (``Simulation``). The computations are
the Rust library's (``ladybug_coverage._core``), run with the GIL released.
See docs/python.md.
"""

from ._core import (
    DEFAULT_TOLERANCE,
    BasisDensity,
    BasisNetwork,
    GaussianMixture,
    LadybugError,
    Partition,
    Simulation,
    coverage,
    scenario_toml,
    scenarios,
    voronoi,
)

__all__ = [
    "DEFAULT_TOLERANCE",
    "BasisDensity",
    "BasisNetwork",
    "GaussianMixture",
    "LadybugError",
    "Partition",
    "Simulation",
    "coverage",
    "scenario_toml",
    "scenarios",
    "voronoi",
]
