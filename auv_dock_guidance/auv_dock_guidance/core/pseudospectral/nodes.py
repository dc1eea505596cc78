"""Collocation nodes, quadrature weights, differentiation and interpolation matrices on [-1, 1].

* Legendre-Gauss-Lobatto (LGL), N + 1 nodes: -1, the roots of dP_N/dt, 1 (4-25); weights (4-29).
* Chebyshev-Gauss-Lobatto (CGL), N + 1 nodes t_i = -cos(pi i / N) (4-33); Clenshaw-Curtis
  weights (4-36)/(4-37) (closed form, valid for odd N too).
* Legendre-Gauss-Radau (LGR, standard form), N nodes: -1 and the roots of (P_{N-1} + P_N)/(1 + t)
  (4-43); weights (4-44).

Interior roots come from ``scipy.special.roots_jacobi`` (Golub-Welsch): the roots of dP_N/dt are
those of the Jacobi polynomial P^(1,1)_{N-1}, and the free LGR nodes those of P^(0,1)_{N-1}.
Differentiation and interpolation use the barycentric form of the Lagrange polynomials
(4-22)/(4-38) (Berrut & Trefethen 2004), which equals (4-27), (4-35) and (4-42) on these nodes and
also gives the non-square Radau matrix (4-42) (collocation rows only).
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import NDArray
from scipy.special import eval_legendre, roots_jacobi

FloatArray = NDArray[np.float64]


def lgl(n: int) -> tuple[FloatArray, FloatArray]:
    """LGL nodes (4-25) and weights (4-29) for polynomial order ``n`` (n + 1 points).

    The quadrature is exact for polynomials of degree <= 2n - 1.
    """
    if n < 1:
        raise ValueError(f"LGL order must be >= 1, got {n}")
    interior = roots_jacobi(n - 1, 1.0, 1.0)[0] if n > 1 else np.zeros(0)
    t = np.concatenate([[-1.0], np.sort(interior), [1.0]])
    w = 2.0 / (n * (n + 1) * eval_legendre(n, t) ** 2)
    return t, w


def cgl(n: int) -> tuple[FloatArray, FloatArray]:
    """CGL nodes (4-33) and Clenshaw-Curtis weights (4-36)/(4-37) for order ``n`` (n + 1 points).

    The quadrature is exact for polynomials of degree <= n. (4-36) writes cos(2 j t_k) for
    cos(2 j theta_k), theta_k = pi k / n; the odd-n form follows Trefethen, Spectral Methods in
    MATLAB (2000), ``clencurt``.
    """
    if n < 1:
        raise ValueError(f"CGL order must be >= 1, got {n}")
    theta = np.pi * np.arange(n + 1) / n
    t = -np.cos(theta)
    w = np.zeros(n + 1)
    inner = np.arange(1, n)
    v = np.ones(n - 1)
    if n % 2 == 0:
        w[0] = w[n] = 1.0 / (n * n - 1)
        for j in range(1, n // 2):
            v -= 2.0 * np.cos(2 * j * theta[inner]) / (4 * j * j - 1)
        v -= np.cos(n * theta[inner]) / (n * n - 1)
    else:
        w[0] = w[n] = 1.0 / (n * n)
        for j in range(1, (n - 1) // 2 + 1):
            v -= 2.0 * np.cos(2 * j * theta[inner]) / (4 * j * j - 1)
    w[inner] = 2.0 * v / n
    return t, w


def lgr(n: int) -> tuple[FloatArray, FloatArray]:
    """Standard LGR nodes (including -1, excluding +1) and weights (4-44); ``n`` points.

    The quadrature is exact for polynomials of degree <= 2n - 2. (Computed once per ``n``: an hp
    mesh has tens of intervals of a few degrees; the arrays returned are the caller's own.)
    """
    if n < 1:
        raise ValueError(f"LGR needs >= 1 point, got {n}")
    t, w = _lgr(n)
    return t.copy(), w.copy()


@functools.lru_cache(maxsize=128)
def _lgr(n: int) -> tuple[FloatArray, FloatArray]:
    free = roots_jacobi(n - 1, 0.0, 1.0)[0] if n > 1 else np.zeros(0)
    t = np.concatenate([[-1.0], np.sort(free)])
    w = np.empty(n)
    w[0] = 2.0 / n**2
    w[1:] = (1.0 - t[1:]) / (n**2 * eval_legendre(n - 1, t[1:]) ** 2)
    return t, w


def barycentric_weights(points: FloatArray) -> FloatArray:
    """w_j = 1 / prod_{k != j} (x_j - x_k), rescaled to max |w| = 1 (the scale cancels)."""
    x = np.asarray(points, dtype=float)
    diff = x[:, None] - x[None, :]
    np.fill_diagonal(diff, 1.0)
    # multiply by 2 / (interval length) per factor against under/overflow at high degree
    span = max(float(np.ptp(x)), 1e-300)
    w: FloatArray = 1.0 / np.prod(diff * (4.0 / span), axis=1)
    return w / float(np.max(np.abs(w)))


@functools.lru_cache(maxsize=256)
def _shared_weights(points: bytes) -> FloatArray:
    """:func:`barycentric_weights` of the points in ``points`` (bytes, so that they can key the
    cache: an hp mesh interpolates on the same few local point sets over and over), read-only."""
    w = barycentric_weights(np.frombuffer(points, dtype=float))
    w.flags.writeable = False
    return w


def differentiation_matrix(points: FloatArray) -> FloatArray:
    """D_ki = d phi_i / dt at t_k for the Lagrange basis on ``points`` ((4-27), (4-35), (4-42)).

    Off-diagonal (w_i / w_k) / (t_k - t_i), diagonal minus the row sum (exact on constants).
    """
    x = np.asarray(points, dtype=float)
    w = barycentric_weights(x)
    diff = x[:, None] - x[None, :]
    np.fill_diagonal(diff, 1.0)
    d: FloatArray = (w[None, :] / w[:, None]) / diff
    np.fill_diagonal(d, 0.0)
    np.fill_diagonal(d, -np.sum(d, axis=1))
    return d


def interpolation_matrix(points: FloatArray, at: FloatArray) -> FloatArray:
    """E with E @ values(points) = the interpolating polynomial at ``at`` (barycentric form 2).

    Works outside [min(points), max(points)] too (extrapolation, as (4-40) does at t_f).
    """
    x = np.asarray(points, dtype=float)
    s = np.atleast_1d(np.asarray(at, dtype=float))
    w = _shared_weights(x.tobytes())
    diff = s[:, None] - x[None, :]
    exact = np.abs(diff) <= 1e-14  # at a support point (np.isclose's test, without its generality)
    diff[exact] = 1.0
    e: FloatArray = w[None, :] / diff
    e /= np.sum(e, axis=1, keepdims=True)
    rows = np.any(exact, axis=1)
    e[rows] = exact[rows].astype(float)
    return e
