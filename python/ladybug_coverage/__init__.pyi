"""Type stub of ladybug_coverage (hand-written; mirrors crates/python/src). Every array
argument accepts an array-like (converted with numpy.asarray(x, dtype=float64)) of the
exact shape given; every array returned is a new numpy array."""

import os
from typing import Callable, Dict, List, Optional, Union

import numpy as np
import numpy.typing as npt

_ArrayLike = npt.ArrayLike
_F64 = npt.NDArray[np.float64]
_I64 = npt.NDArray[np.int64]
_Bool = npt.NDArray[np.bool_]

DEFAULT_TOLERANCE: float
"""rule="auto"'s default tolerance (1e-10): centroid error relative to the cell's size,
mass error relative."""

class LadybugError(ValueError):
    """Invalid input or a failed computation; the message names the field and the value."""

class Partition:
    """The Voronoi cells V_i of the robots in Q (sec. II)."""

    @property
    def generators(self) -> _F64:
        """p_i, (n, 2)."""
    @property
    def region(self) -> _F64:
        """Q's vertices, counter-clockwise, (k, 2)."""
    @property
    def cells(self) -> List[_F64]:
        """V_i, one (k_i, 2) array each, counter-clockwise."""
    @property
    def vertices(self) -> _F64:
        """All cells' vertices concatenated, (M, 2)."""
    @property
    def offsets(self) -> _I64:
        """(n + 1,): cell i is vertices[offsets[i]:offsets[i + 1]]."""
    @property
    def neighbors(self) -> List[_I64]:
        """For each robot, the robots whose cells share an edge with its cell."""
    @property
    def areas(self) -> _F64:
        """|V_i|, (n,)."""
    @property
    def on_boundary(self) -> _Bool:
        """Whether V_i has an edge on Q's boundary, (n,)."""
    def __len__(self) -> int: ...

def voronoi(positions: _ArrayLike, region: Optional[_ArrayLike] = None) -> Partition:
    """The Voronoi partition of `region` ((k, 2) convex polygon, default the unit square)
    by `positions` (n, 2)."""

class GaussianMixture:
    """phi(q) = offset + sum_j w_j / (sigma_j sqrt(2 pi)) exp(-|q - mu_j|^2 / (2 sigma_j^2))
    (eq. 11)."""

    def __init__(
        self,
        means: _ArrayLike,
        sigmas: _ArrayLike,
        weights: _ArrayLike,
        offset: float = 0.0,
    ) -> None:
        """means (k, 2), sigmas (k,) > 0, weights (k,) >= 0, offset >= 0."""
    @staticmethod
    def paper() -> "GaussianMixture":
        """Sec. III-B: weights 100, sigma 0.18, at (1/6, 1/6) and (5/6, 5/6)."""
    @property
    def means(self) -> _F64: ...
    @property
    def sigmas(self) -> _F64: ...
    @property
    def weights(self) -> _F64: ...
    @property
    def offset(self) -> float: ...
    def __call__(self, q: _ArrayLike) -> _F64:
        """phi at every row of q (N, 2): (N,)."""

class BasisNetwork:
    """K(q) (eq. 12, 35): an optional constant 1, then Gaussians
    1/(sigma sqrt(2 pi)) exp(-|q - mu_j|^2 / (2 sigma^2))."""

    def __init__(self, centres: _ArrayLike, sigma: float, constant: bool = True) -> None: ...
    @staticmethod
    def grid(
        nx: int,
        ny: int,
        sigma: float,
        region: Optional[_ArrayLike] = None,
        constant: bool = True,
    ) -> "BasisNetwork":
        """Gaussians centred in an nx x ny grid over the region's bounding box."""
    @staticmethod
    def paper() -> "BasisNetwork":
        """Sec. IV-B: the constant and a 3 x 3 grid of sigma = 0.18 (m = 10)."""
    @property
    def constant(self) -> bool: ...
    @property
    def centres(self) -> _F64: ...
    @property
    def sigmas(self) -> _F64: ...
    def __len__(self) -> int:
        """m."""
    def __call__(self, q: _ArrayLike) -> _F64:
        """K(q) at every row of q (N, 2): (N, m)."""
    def density(self, a: _ArrayLike, a_min: float) -> "BasisDensity":
        """phi = K(q)^T a, every a(j) >= a_min > 0 (eq. 12-13)."""

class BasisDensity:
    """phi(q) = K(q)^T a with known a (eq. 12)."""

    @property
    def parameters(self) -> _F64: ...
    @property
    def a_min(self) -> float: ...
    def __call__(self, q: _ArrayLike) -> _F64:
        """phi at every row of q (N, 2): (N,)."""

Density = Union[GaussianMixture, BasisDensity, Callable[[_F64], _ArrayLike]]
"""A built-in density, or any callable mapping an (N, 2) float64 array of points to N
positive finite values (called per chunk of up to 128 quadrature points; slower)."""

Rule = Union[str, int]
"""'auto' (accuracy-driven, default), 'adaptive', 'paper-grid', or a triangle-rule degree
1..30."""

def coverage(
    positions: _ArrayLike,
    density: Density,
    region: Optional[_ArrayLike] = None,
    rule: Optional[Rule] = None,
    tolerance: Optional[float] = None,
) -> Dict[str, Union[_F64, _I64, _Bool, float]]:
    """Per robot: mass M (n,), moment L (n, 2) (eq. 2), centroid C (n, 2) (eq. 3), error
    e = C - p (n, 2) (eq. 4), cost (n,) and total_cost H (eq. 1); error_estimate (n,) when
    the rule gives one ('auto', 'adaptive'); at_floor (n,) bool; evaluations (n,) int."""

class Simulation:
    """A scenario (built-in name or TOML file in the CLI's format) stepped from Python:
    the loop of `ladybug run`, bit for bit."""

    def __init__(
        self,
        scenario: Union[str, "os.PathLike[str]"],
        *,
        robots: Optional[int] = None,
        seed: Optional[int] = None,
        dt: Optional[float] = None,
        duration: Optional[float] = None,
        integrator: Optional[str] = None,
    ) -> None:
        """The overrides of `ladybug run`: --robots, --seed (exploration signs), --dt,
        --duration, --integrator ('euler', 'rk4', 'semi-implicit-euler')."""
    def step(self, steps: int = 1) -> None:
        """Take `steps` steps of dt."""
    @property
    def positions(self) -> _F64:
        """p_i now, (n, 2)."""
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def adaptive(self) -> bool: ...
    @property
    def robots(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def region(self) -> _F64: ...
    @property
    def exploration_gains(self) -> _F64:
        """f_i, (n,)."""
    def metrics(self) -> Dict[str, Union[float, int, _F64]]:
        """time, cost (H, eq. 1), mean_true_error (mean |e_i|, eq. 4),
        min_explored_fraction; learned density also: lyapunov (V, eq. 27),
        mean_estimated_error, min_pe_eigenvalue, pe_robots, mean_parameter_error,
        pe_eigenvalues (n,) (mineig Lambda_i, eq. 34)."""
    def run(
        self, duration: Optional[float] = None, record_every: Optional[int] = None
    ) -> Dict[str, _F64]:
        """Run for `duration` (default the scenario's) recording now, every `record_every`
        steps and at the end: the metrics as (records,) arrays (pe_eigenvalues
        (records, n)), and trajectories (records, n, 2)."""

def scenarios() -> List[str]:
    """The built-in scenarios' names."""

def scenario_toml(name: str) -> str:
    """A built-in scenario as TOML."""
