"""The one result type every trajectory generator returns (docs/conventions.md §6)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: ``sample(t) -> (x, u)``: states (K, n) and controls (K, 3) at times t (K,), seconds from plan start.
Sampler = Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], NDArray[np.float64]]]


@dataclass(frozen=True)
class TrajectoryResult:
    """A planned docking trajectory, successful or not; callers branch on ``success``.

    Attributes
    ----------
    success : the solver converged and the NLP's constraints hold.
    status : the solver's own status word (e.g. IPOPT's ``Solve_Succeeded``).
    message : one line for humans.
    method : generator name (``"idvd"``, ...).
    t : (K,) node times in s from the plan start (t[0] = 0, t[-1] = tf).
    x : (K, 7) states [x, y, z, psi, u, w, r] at the nodes (m, rad, m/s, rad/s; heading unwrapped).
    u : (K, 3) controls [Tu, Tw, Tr] at the nodes (N, N, N m).
    cost : objective value of the NLP (normalised, see ``DockingProblem.objective_value``).
    solve_time_s : wall time of the solver call.
    iterations : solver iterations.
    n_decision_variables : size of the NLP's decision vector.
    sample : evaluates the trajectory between nodes at the generator's own accuracy, or None
        (then evaluation interpolates the nodes).
    decision : named decision variables at the solution (SI units).
    warm_start : opaque data a generator accepts back to warm-start a re-solve.
    diagnostics : generator-specific extras (e.g. the pseudospectral methods' mesh, initial
        guess, NLP size, costates and post-optimality report).
    """

    success: bool
    status: str
    message: str
    method: str
    t: NDArray[np.float64]
    x: NDArray[np.float64]
    u: NDArray[np.float64]
    cost: float
    solve_time_s: float
    iterations: int
    n_decision_variables: int
    sample: Sampler | None = None
    decision: dict[str, float] = field(default_factory=dict)
    warm_start: Any = None
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def tf(self) -> float:
        """Arrival time (s from the plan start)."""
        return float(self.t[-1])
