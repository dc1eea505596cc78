"""The simulated vehicle: the 6-DoF model (:mod:`.six_dof`) driven by the thrusters
(:mod:`.thrusters`) through their first-order lag, integrated with RK4 (:mod:`.integrators`).

Plant state (17,): the 12 states of :mod:`.six_dof` followed by the five actual thrusts (N).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .integrators import rk4_step
from .sim_params import SimVehicleParams
from .six_dof import SixDofCoefficients, six_dof_rhs
from .thrusters import N_THRUSTERS, ThrusterLayout

__all__ = ["PLANT_STATES", "SimulatedVehicle", "initial_plant_state", "nose_position", "plant_rhs"]

PLANT_STATES = 12 + N_THRUSTERS


def plant_rhs(
    x: Sequence[float],
    command: Sequence[float],
    k: SixDofCoefficients,
    layout: ThrusterLayout,
    current: Sequence[float],
) -> list[float]:
    """d/dt of the plant state: (3-17) with tau = L_c T (3-16) and T_dot = (T_cmd - T) / tau_T."""
    thrusts = x[12:]
    body = six_dof_rhs(x[:12], layout.wrench(thrusts), k, current[0], current[1], current[2])
    inv_tau = 1.0 / layout.time_constant_s
    t0, t1, t2, t3, t4 = thrusts
    c0, c1, c2, c3, c4 = command
    body += (
        (c0 - t0) * inv_tau,
        (c1 - t1) * inv_tau,
        (c2 - t2) * inv_tau,
        (c3 - t3) * inv_tau,
        (c4 - t4) * inv_tau,
    )
    return body


class SimulatedVehicle:
    """A vehicle with fixed coefficients; :meth:`step` advances a plant state under a thruster
    command held constant over the step (zero-order hold, as a digital controller applies it).

    Parameters
    ----------
    params : 6-DoF coefficients (possibly perturbed).
    """

    def __init__(self, params: SimVehicleParams) -> None:
        self.params = params
        self.coefficients = SixDofCoefficients.from_params(params)
        self.layout = ThrusterLayout.from_params(params)

    def rhs(
        self, x: Sequence[float], command: Sequence[float], current: Sequence[float]
    ) -> list[float]:
        """:func:`plant_rhs` with this vehicle's coefficients."""
        return plant_rhs(x, command, self.coefficients, self.layout, current)

    def step(
        self,
        t: float,
        x: Sequence[float],
        command: Sequence[float],
        current: Sequence[float],
        h: float,
        substeps: int = 1,
    ) -> list[float]:
        """The plant state ``h`` seconds later (``substeps`` RK4 steps), under the saturated
        thruster ``command`` (5 floats, N) and the current (3 floats, m/s in {n})."""
        k, layout = self.coefficients, self.layout

        def f(_t: float, s: Sequence[float]) -> list[float]:
            return plant_rhs(s, command, k, layout, current)

        dt = h / substeps
        for j in range(substeps):
            x = rk4_step(f, t + j * dt, x, dt)
        return list(x)


def initial_plant_state(state7: NDArray[np.float64], thrusts: Sequence[float]) -> list[float]:
    """Plant state for a reduced-model state [x, y, z, psi, u, w, r] (level, no sway, no roll or
    pitch rate) with the thrusters already delivering ``thrusts``."""
    x, y, z, psi, u, w, r = (float(a) for a in state7)
    return [x, y, z, 0.0, 0.0, psi, u, 0.0, w, 0.0, 0.0, r, *map(float, thrusts)]


def nose_position(x: Sequence[float], nose_x_m: float) -> tuple[float, float, float]:
    """Position in {n} of the point ``nose_x_m`` ahead of the origin on the body x axis."""
    theta, psi = x[4], x[5]
    ct = math.cos(theta)
    return (
        x[0] + nose_x_m * ct * math.cos(psi),
        x[1] + nose_x_m * ct * math.sin(psi),
        x[2] - nose_x_m * math.sin(theta),
    )
