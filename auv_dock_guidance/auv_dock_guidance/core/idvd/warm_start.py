"""IDVD's warm start: a previous plan's solution as the starting point of a re-plan (Fig. 5.29).

The receding horizon re-solves the same NLP structure from a later start, often to a moved dock;
the previous decision vector and multipliers seed the solve, carried into the new problem's
scaling.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..problem import DockingProblem
from .checks import Checks
from .nlp import IdvdNlp, jerk_scale


@dataclass(frozen=True)
class WarmStart:
    """What a result of the IDVD generator hands back to warm-start a re-plan."""

    key: tuple[Any, ...]
    z: NDArray[np.float64]
    tau_scale: float
    lam_g: NDArray[np.float64] | None
    lam_x: NDArray[np.float64]
    checks: Checks  # the check points this solution was solved with
    jerk_scale: float  # of the problem it solved


def carried_over(
    ws: WarmStart, problem: DockingProblem, nlp: IdvdNlp, tau_scale: float
) -> NDArray[np.float64]:
    """A previous solution's decision vector as the guess for ``problem`` (a replan from a later
    start, often to a moved dock), in the new problem's scaling.

    tau_f keeps its fraction of a fixed arrival time (or, with a free one, its ratio to the
    jerk scale L, the start-dock distance), and the end jerks P''' keep their physical values
    (the variables are P''' tau_f^3 / L). Carrying the raw vector over kept the old tau_f (120 s
    of virtual arc for an 80 s replan) and made SQP's first steps overshoot.
    """
    z = ws.z.copy()
    scale = jerk_scale(problem)
    tau_f_old = z[0] * ws.tau_scale
    if problem.free_time:
        z[0] = tau_f_old * scale / ws.jerk_scale / tau_scale
    tau_f = z[0] * tau_scale
    jerks = [i for i, name in enumerate(nlp.names) if name.startswith("jerk")]
    z[jerks] *= ws.jerk_scale / scale * (tau_f / tau_f_old) ** 3
    return z
