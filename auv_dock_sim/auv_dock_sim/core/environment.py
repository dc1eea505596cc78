"""Environment of the simulated vehicle (docs/design.md §4): water current, navigation noise (the
thesis's "state estimation block", 3.4) and the hydrodynamic-uncertainty knob of the Monte Carlo
campaigns (thesis 4.8.1 / 5.5: coefficients perturbed by about 10 %).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.signal import lfilter

from auv_dock_guidance.core.config import ANGLE_DEG, DISTANCE_M, DURATION_S, RATE_DEG_S, SPEED_M_S

from .sim_params import SimVehicleParams

__all__ = [
    "ConstantCurrent",
    "CurrentField",
    "NavigationNoise",
    "navigation_noise",
    "perturb_hydrodynamics",
]


class CurrentField(Protocol):
    """Water velocity in {n} (m/s, (3,)) at a position in {n} (m, (3,)) and time (s).

    The vehicle model treats the current as locally constant and irrotational (exact for
    :class:`ConstantCurrent`; a slowly varying field is sampled once per control step).
    """

    def __call__(self, position: NDArray[np.float64], t: float) -> NDArray[np.float64]: ...


@dataclass(frozen=True)
class ConstantCurrent:
    """Uniform, steady current (c_x, c_y, c_z) in {n} (m/s), the (3-18) current."""

    north: float = 0.0
    east: float = 0.0
    down: float = 0.0

    def __call__(self, position: NDArray[np.float64], t: float) -> NDArray[np.float64]:
        return np.array([self.north, self.east, self.down])


@dataclass(frozen=True)
class NavigationNoise:
    """Navigation errors: stationary standard deviations (YAML units; 0 = exact) of the horizontal
    position (north and east each), depth, heading, surge, heave and yaw rate, and the correlation
    time of a first-order Gauss-Markov process (0 = white noise).

    The estimate handed to the controller is the true [x, y, z, psi, u, w, r] plus these errors. A
    navigation filter's (INS/DVL) output errors are correlated in time rather than white, hence
    the Gauss-Markov model e_k = a e_(k-1) + sqrt(1 - a^2) sigma n_k, a = exp(-dt / tau_c).
    """

    position_m: float = field(default=0.0, metadata=DISTANCE_M())
    depth_m: float = field(default=0.0, metadata=DISTANCE_M())
    heading_deg: float = field(default=0.0, metadata=ANGLE_DEG("nonneg"))
    surge_m_s: float = field(default=0.0, metadata=SPEED_M_S("nonneg"))
    heave_m_s: float = field(default=0.0, metadata=SPEED_M_S("nonneg"))
    yaw_rate_deg_s: float = field(default=0.0, metadata=RATE_DEG_S("nonneg"))
    correlation_time_s: float = field(default=0.0, metadata=DURATION_S())

    @property
    def sigmas(self) -> NDArray[np.float64]:
        """(7,) sigmas of [x, y, z, psi, u, w, r] in SI units (m, rad, m/s, rad/s)."""
        return np.array(
            [
                self.position_m,
                self.position_m,
                self.depth_m,
                math.radians(self.heading_deg),
                self.surge_m_s,
                self.heave_m_s,
                math.radians(self.yaw_rate_deg_s),
            ]
        )


def navigation_noise(
    noise: NavigationNoise, steps: int, dt: float, rng: np.random.Generator
) -> NDArray[np.float64]:
    """(steps, 7) navigation errors at ``steps`` control steps ``dt`` apart (s), drawn from ``rng``
    (stationary from the first step)."""
    white = rng.standard_normal((steps, 7)) * noise.sigmas
    if noise.correlation_time_s == 0.0 or steps == 0:
        return white
    a = math.exp(-dt / noise.correlation_time_s)
    out = np.empty_like(white)
    out[0] = white[0]
    if steps > 1:
        out[1:], _ = lfilter(
            [math.sqrt(1.0 - a * a)], [1.0, -a], white[1:], axis=0, zi=a * white[0][None, :]
        )
    return out


#: Coupled added-mass entries that must stay equal (a symmetric M_A, as ideal-fluid theory gives):
#: each pair is scaled by one factor.
_SYMMETRIC_PAIRS = {"n_vdot": "y_rdot", "m_wdot": "z_qdot"}


def perturb_hydrodynamics(
    params: SimVehicleParams, uncertainty: float, rng: np.random.Generator
) -> SimVehicleParams:
    """A copy of ``params`` with every hydrodynamic coefficient (added mass, damping, lift; not
    the rigid-body mass, inertia or restoring terms) scaled by its own factor drawn uniformly from
    [1 - uncertainty, 1 + uncertainty] (the symmetric added-mass couplings share one factor).

    Parameters
    ----------
    params : nominal coefficients.
    uncertainty : half-width of the factor range, in [0, 1) (0.1 = +-10 %).
    rng : seeded generator.

    Raises
    ------
    ValueError
        If ``uncertainty`` is outside [0, 1).
    """
    if not 0.0 <= uncertainty < 1.0:
        raise ValueError(f"uncertainty must be in [0, 1), got {uncertainty}")
    names = [n for n in SimVehicleParams.HYDRODYNAMIC_FIELDS if n not in _SYMMETRIC_PAIRS]
    factors = dict(zip(names, rng.uniform(1.0 - uncertainty, 1.0 + uncertainty, len(names))))
    for twin, name in _SYMMETRIC_PAIRS.items():
        factors[twin] = factors[name]
    return dataclasses.replace(
        params, **{n: getattr(params, n) * float(f) for n, f in factors.items()}
    )
