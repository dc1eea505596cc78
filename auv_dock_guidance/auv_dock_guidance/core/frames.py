"""Rotation between the body frame {b} (FRD) and the NED frame {n} of the thesis (3-3): one
definition for the estimator, the 6-DoF model and the ROS conversions."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray


def rotation_body_to_ned(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """R_b^n of (3-3) (Fossen 2011, (2.18)): zyx Euler angles (rad) -> (3, 3) rotation {b} -> {n}."""
    cf, sf = math.cos(roll), math.sin(roll)
    ct, st = math.cos(pitch), math.sin(pitch)
    cp, sp = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
            [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
            [-st, sf * ct, cf * ct],
        ]
    )


def water_relative_state7(
    eta: NDArray[np.float64],
    nu: NDArray[np.float64],
    current_ned: Sequence[float] | NDArray[np.float64] = (0.0, 0.0, 0.0),
) -> NDArray[np.float64]:
    """The 7-state [x, y, z, psi, u, w, r] (NED; water-relative u, w) of (3-18)-(3-21) from the
    pose ``eta`` (6,) and the body velocity over ground ``nu`` (6,), removing the current
    ``current_ned`` (m/s in {n}): nu_r = nu - R_b^n(phi, theta, psi)^T v_c."""
    c = [float(v) for v in current_ned] + [0.0] * (3 - len(current_ned))
    cu, _, cw = ned_to_body(float(eta[3]), float(eta[4]), float(eta[5]), c)
    return np.array([eta[0], eta[1], eta[2], eta[5], nu[0] - cu, nu[2] - cw, nu[5]], dtype=float)


def ned_to_body(
    roll: float, pitch: float, yaw: float, v: Sequence[float]
) -> tuple[float, float, float]:
    """R_b^n(phi, theta, psi)^T v: a vector of {n} in {b} (the columns of
    :func:`rotation_body_to_ned`), in scalar arithmetic: one vector per message or simulation
    step, where a (3, 3) array costs more than the arithmetic."""
    cf, sf = math.cos(roll), math.sin(roll)
    ct, st = math.cos(pitch), math.sin(pitch)
    cp, sp = math.cos(yaw), math.sin(yaw)
    n, e, d = v
    return (
        ct * cp * n + ct * sp * e - st * d,
        (sf * st * cp - cf * sp) * n + (sf * st * sp + cf * cp) * e + sf * ct * d,
        (cf * st * cp + sf * sp) * n + (cf * st * sp - sf * cp) * e + cf * ct * d,
    )
