"""IDVD's reference functions and their coefficients, thesis chapter 5.

Per coordinate, the path is a polynomial plus two sines in the scaled virtual arc
tau_bar = tau / tau_f in [0, 1]: (5-25) (degree 5, "quintic-trig") or (5-2) (degree 3,
"cubic-trig"). The coefficients follow linearly from the boundary conditions (5-3)-(5-6) and, for
(5-25), the free jerks at both ends: the system (5-9) / (5-29).

Choice where the thesis is inconsistent (README.md): the final velocity (5-4) includes the
current, x'(tau_f) = u_f cos(psi_f) + c_x, as (3-18) demands; the literal (5-4) leaves c_x, c_y
out, which contradicts the model in a current.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import casadi as ca
import numpy as np
from numpy.typing import NDArray

BasisName = Literal["quintic-trig", "cubic-trig"]

_POLY_DEGREE = {"quintic-trig": 5, "cubic-trig": 3}


def basis_matrix(tau_bar: Any, derivative: int, basis: BasisName) -> Any:
    """Rows [1, t, ..., t^n, sin(pi t), sin(2 pi t)] differentiated ``derivative`` times in t.

    n = 5 for (5-25), 3 for (5-2); shape (len(tau_bar), n + 3). ``tau_bar`` may be a CasADi SX
    column (check points that are NLP parameters); then the result is SX.
    """
    if not isinstance(tau_bar, ca.SX):
        return numeric_basis_matrices(tau_bar, basis, (derivative,))[0]
    cols = []
    for n in range(_POLY_DEGREE[basis] + 1):
        if derivative > n:
            cols.append(0.0 * tau_bar)
        else:
            cols.append(math.perm(n, derivative) * tau_bar ** (n - derivative))
    for k in (1, 2):
        w = k * np.pi
        cols.append(w**derivative * ca.sin(w * tau_bar + derivative * np.pi / 2.0))
    return ca.horzcat(*cols)


def numeric_basis_matrices(
    tau_bar: Any, basis: BasisName, derivatives: tuple[int, ...] = (0, 1, 2, 3)
) -> list[NDArray[np.float64]]:
    """:func:`basis_matrix` of numbers for each of ``derivatives``: the same expressions, with
    the powers of tau_bar computed once for all of them, each matrix filled in place."""
    tb = np.asarray(tau_bar, dtype=float).ravel()
    degree = _POLY_DEGREE[basis]
    powers = [tb**k for k in range(degree + 1)]
    out = []
    for derivative in derivatives:
        m = np.empty((tb.size, degree + 3))
        for n in range(degree + 1):
            if derivative > n:
                np.multiply(0.0, tb, out=m[:, n])
            else:
                np.multiply(math.perm(n, derivative), powers[n - derivative], out=m[:, n])
        for k in (1, 2):
            w = k * np.pi
            m[:, degree + k] = w**derivative * np.sin(w * tb + derivative * np.pi / 2.0)
        out.append(m)
    return out


def boundary_matrix(basis: BasisName) -> NDArray[np.float64]:
    """The linear system (5-9) / (5-29): rows are the basis's derivatives 0..d at tau_bar = 0 and 1,
    in the order [P(0), P(1), P'(0), P'(1), ...]."""
    orders = 4 if basis == "quintic-trig" else 3
    rows = []
    for d in range(orders):
        rows.append(basis_matrix(np.array([0.0, 1.0]), d, basis))
    return np.concatenate(rows, axis=0)


@dataclass(frozen=True)
class Boundary:
    """Boundary data entering the coefficient solve (5-29) (floats or CasADi expressions):
    position (5-3), velocity (5-4) and acceleration (5-5) of the path at the ends (the final
    acceleration is zero, (5-6)), and the end jerks of (5-25)."""

    p0: Any
    pf: Any
    v0: Any
    vf: Any
    a0: Any
    jerk0: Any
    jerkf: Any


def coefficients(
    ops: Any, ainv: NDArray[np.float64], bc: Boundary, tau_f: Any, basis: BasisName
) -> list[Any]:
    """Per-axis coefficient vectors from (5-29): A c = [P0, Pf, tau_f P'0, tau_f P'f,
    tau_f^2 P''0, tau_f^2 P''f (= 0, (5-6)), tau_f^3 P'''0, tau_f^3 P'''f]; ``ainv`` is the
    inverse of :func:`boundary_matrix`, ``ops`` :class:`.ops.Num` or :class:`.ops.Sym`."""
    coeffs = []
    for k in range(3):
        rhs = [bc.p0[k], bc.pf[k], tau_f * bc.v0[k], tau_f * bc.vf[k], tau_f**2 * bc.a0[k], 0.0]
        if basis == "quintic-trig":
            rhs += [tau_f**3 * bc.jerk0[k], tau_f**3 * bc.jerkf[k]]
        coeffs.append(ops.const(ainv) @ ops.vec(rhs))
    return coeffs


def jerk_orientation(jerk: NDArray[np.float64]) -> tuple[float, float, float]:
    """Magnitude, horizontal orientation (azimuth from north) and vertical orientation (elevation,
    positive down) of a jerk vector: the thesis's parametrisation of the jerk BCs (Table 5.1)."""
    jx, jy, jz = (float(v) for v in jerk)
    return float(np.linalg.norm(jerk)), math.atan2(jy, jx), math.atan2(jz, math.hypot(jx, jy))
