"""IDVD's inverse dynamics: states and thrusts of a path, thesis (5-12) and (5-20)-(5-22).

Time derivatives of the path come analytically through the chain rule (5-12) with the speed factor
of :mod:`.speed` (README.md: not by finite differences); the model (3-18)-(3-21) then gives the
states and the thrusts. One definition serves the NLP (CasADi) and the checks and sampler of a
result (numpy), see :mod:`.ops`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from ..model import hydrodynamic_forces
from ..problem import DockingProblem
from .basis import BasisName, basis_matrix, numeric_basis_matrices
from .speed import speed_factor, speed_shape, time_of_arc


@dataclass(frozen=True)
class Profile:
    """The trajectory at a set of tau_bar points by inverse dynamics: each field a (K,) array of
    numbers or a CasADi SX column, SI units, {n} frame (NED) and body FRD."""

    t: Any  # time from the start (s), the time map of :mod:`.speed`
    lam: Any  # speed factor lambda = dtau/dt (5-11)
    pos: tuple[Any, Any, Any]  # path x, y, z (m)
    psi: Any  # heading (rad, wrapped to (-pi, pi])
    u: Any  # surge (m/s)
    w: Any  # heave (m/s)
    r: Any  # yaw rate (rad/s)
    Tu: Any  # surge thrust (N) (5-21)
    Tw: Any  # heave thrust (N)
    Tr: Any  # yaw moment (N m)


@dataclass(frozen=True)
class NodeSet:
    """Constant data of a set of tau_bar points: basis derivatives and speed-factor shape."""

    tau_bar: Any  # (K,) numbers, or an SX column of NLP parameters
    basis: tuple[Any, ...]
    shape: tuple[Any, ...]

    @classmethod
    def make(cls, tau_bar: Any, basis: BasisName) -> NodeSet:
        if isinstance(tau_bar, ca.SX):
            bases = tuple(basis_matrix(tau_bar, d, basis) for d in range(4))
            return cls(tau_bar, bases, speed_shape(tau_bar))
        tb = np.asarray(tau_bar, dtype=float)
        return cls(tb, tuple(numeric_basis_matrices(tb, basis)), speed_shape(tb))


def profile(
    ops: Any,
    nodes: NodeSet,
    coeffs: list[Any],
    tau_f: Any,
    kappa: Any,
    current: tuple[Any, Any],
    problem: DockingProblem,
    smooth_eps: float,
) -> Profile:
    """States, thrusts and time at ``nodes`` by inverse dynamics (5-20)-(5-22).

    Time derivatives of the path p(t) = P(tau(t)) by the chain rule (5-12), with ' = d/dtau:
    v = lam P', a = lam^2 P'' + lam lam' P', j = lam (lam^2 P''' + 3 lam lam' P'' + (lam'^2 +
    lam lam'') P'). Then h = v_xy - c, u = |h|, psi = atan2(h_y, h_x), w = v_z (5-20),
    udot = h.a/u (5-22), r = h x a / u^2, rdot = h x j / u^2 - 2 r udot / u, and the thrusts (5-21).
    """
    big_phi, phi, dphi, ddphi = (ops.const(s) for s in nodes.shape)
    lam, lam_t, lam_tt = speed_factor(phi, dphi, ddphi, kappa, tau_f)
    pos, vel, acc, jerk = [], [], [], []
    for axis, c in enumerate(coeffs):
        d = [ops.const(b) @ c for b in nodes.basis[:3]]
        d1, d2 = d[1] / tau_f, d[2] / tau_f**2
        pos.append(d[0])
        vel.append(lam * d1)
        acc.append(lam**2 * d2 + lam * lam_t * d1)
        if axis < 2:  # the yaw acceleration needs the horizontal jerk only
            d3 = (ops.const(nodes.basis[3]) @ c) / tau_f**3
            jerk.append(
                lam * (lam**2 * d3 + 3.0 * lam * lam_t * d2 + (lam_t**2 + lam * lam_tt) * d1)
            )
    hx, hy = vel[0] - current[0], vel[1] - current[1]
    u_sq = hx**2 + hy**2
    u = u_sq**0.5
    udot = (hx * acc[0] + hy * acc[1]) / u
    r = (hx * acc[1] - hy * acc[0]) / u_sq
    rdot = (hx * jerk[1] - hy * jerk[0]) / u_sq - 2.0 * r * udot / u
    w, wdot = vel[2], acc[2]
    veh = problem.vehicle
    fx, fz, fn = hydrodynamic_forces(u, w, r, veh, smooth_eps)
    return Profile(
        t=time_of_arc(ops.const(nodes.tau_bar), big_phi, tau_f, kappa),
        lam=lam,
        pos=(pos[0], pos[1], pos[2]),
        psi=ops.atan2(hy, hx),
        u=u,
        w=w,
        r=r,
        Tu=veh.mass_surge_kg * udot - fx,
        Tw=veh.mass_heave_kg * wdot - fz,
        Tr=veh.inertia_yaw_kg_m2 * rdot - fn,
    )
