"""hp-adaptive mesh refinement for the multi-interval LGR method (thesis 4.5.1-4.5.5).

After each NLP solve, every interval is checked at L support points between its collocation
points: the dynamics residual (4-46) and the path-constraint violation (4-47). An interval whose
largest error e_max exceeds the tolerance eps_d is refined: if the curvature ratio (4-48)/(4-49)
of the worst state component is below r_max, its degree grows by (4-50); otherwise (or if the
new degree would pass the maximum) it is split into n_k subintervals (4-51) placed by the
curvature density (4-52)-(4-55).

Choices where the thesis is silent (documented in the settings file):
* support points: the N_k + 1 LGR points of the interval (they interleave the N_k collocation
  points), plus its end point;
* the error of (4-46) is divided by 1 + max |X_j| over the interval (a relative error, so
  positions in metres and rates in rad/s share one tolerance); (4-47) uses violations relative to
  each bound and to each sphere radius, for the state constraints (yaw rate, 10-state thrusts,
  no-fly spheres): control bounds hold at the collocation points, where the controls live;
* the default error is (4-46) integrated over the interval (the state error, GPOPS-II form,
  ``hp_error_estimate: integrated``) rather than the residual itself (``residual``): see
  :func:`interval_errors` for why the literal residual stalls on S4;
* new subintervals start at the minimum degree; with ``keep_points_on_split`` (default) a split
  interval gets at least ceil(N_k+ / N_min) subintervals, N_k+ the degree (4-50) would have given
  it (Patterson, Hager & Rao 2015), so a split never lowers the number of collocation points the
  degree rule asked for ((4-51) alone cut a degree-12 interval into 2 x degree 4, and
  the error of the next mesh rose: S2 1.2e-6 -> 7.9e-6).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..problem import DockingProblem
from . import nodes
from .grid import Grid, Segment
from .transcription import Structure, dynamics

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class MeshSettings:
    """Parameters of the hp rules (4-46)-(4-55)."""

    tolerance: float  # eps_d
    max_iterations: int
    min_degree: int
    max_degree: int
    degree_increment: int  # A of (4-50)
    subdivision_factor: int  # beta of (4-51)
    max_curvature_ratio: float  # r_max of (4-49)
    max_subintervals: int
    keep_points_on_split: bool = True


@dataclass(frozen=True)
class IntervalError:
    """Error of one interval: e_max over (4-46)/(4-47), the worst state component, and the
    curvature ratio r_k (4-49) of that component."""

    max_error: float
    dynamics_error: float
    path_error: float
    component: int
    curvature_ratio: float


def _segment_values(
    grid: Grid, seg: Segment, k: int, x: FloatArray, u: FloatArray
) -> tuple[FloatArray, FloatArray]:
    xs = x[:, seg.offset : seg.offset + seg.support.size]
    row0 = sum(s.n_colloc for s in grid.segments[:k])
    return xs, u[:, row0 : row0 + seg.n_colloc]


@dataclass(frozen=True)
class _LocalMatrices:
    """The matrices an interval's error estimate uses at its check points (the N_k + 1 LGR points
    and +1). They depend on its local support points alone (the LGR points of its degree and +1),
    so every interval of a degree shares them: made once per degree (a mesh has tens of
    intervals, an hp solve several meshes), read-only."""

    state: FloatArray  # support values -> the state polynomial at the check points
    control: FloatArray  # collocation values -> the control polynomial at the check points
    derivative: FloatArray  # the differentiation matrix at the support points
    integral: FloatArray  # :func:`_integration_matrix` at the check points


@functools.lru_cache(maxsize=256)
def _cached_local_matrices(support: bytes, n_colloc: int) -> _LocalMatrices:
    points = np.frombuffer(support, dtype=float)
    check = np.append(nodes.lgr(n_colloc + 1)[0], 1.0)
    out = _LocalMatrices(
        state=nodes.interpolation_matrix(points, check),
        control=nodes.interpolation_matrix(points[:n_colloc], check),
        derivative=nodes.differentiation_matrix(points),
        integral=_integration_matrix(check),
    )
    for matrix in (out.state, out.control, out.derivative, out.integral):
        matrix.flags.writeable = False
    return out


def _local_matrices(seg: Segment) -> _LocalMatrices:
    return _cached_local_matrices(np.asarray(seg.support, dtype=float).tobytes(), seg.n_colloc)


@functools.lru_cache(maxsize=256)
def _fine_grid(support: bytes, n_fine: int) -> tuple[FloatArray, FloatArray]:
    """n_fine points evenly over [-1, 1] and the interpolation from the support points to them
    (shared, like :func:`_cached_local_matrices`, by every interval of a degree; read-only)."""
    tau = np.linspace(-1.0, 1.0, n_fine)
    e = nodes.interpolation_matrix(np.frombuffer(support, dtype=float), tau)
    tau.flags.writeable = e.flags.writeable = False
    return tau, e


def _curvature(seg: Segment, xm: FloatArray, n_fine: int = 60) -> tuple[FloatArray, FloatArray]:
    """kappa(tau) of (4-48) for the state polynomial with support values xm, on a fine grid."""
    support = np.asarray(seg.support, dtype=float).tobytes()
    d = _cached_local_matrices(support, seg.n_colloc).derivative
    tau, e = _fine_grid(support, n_fine)
    d1 = e @ (d @ xm)
    d2 = e @ (d @ (d @ xm))
    return tau, np.abs(d2) / (1.0 + d1**2) ** 1.5


def _integration_matrix(points: FloatArray) -> FloatArray:
    """Q with (Q @ g)_l = integral from -1 to points_l of the polynomial interpolating g."""
    m = points.size
    lagrange = np.linalg.solve(np.polynomial.legendre.legvander(points, m - 1), np.eye(m))
    q = np.polynomial.legendre.legval(
        points, np.polynomial.legendre.legint(lagrange, lbnd=-1.0, axis=0)
    ).T
    return np.asarray(q, dtype=np.float64)  # float64 already; numpy's stubs widen legval's type


def interval_errors(
    problem: DockingProblem,
    grid: Grid,
    structure: Structure,
    x: FloatArray,
    u: FloatArray,
    tf: float,
    estimate: str = "residual",
) -> list[IntervalError]:
    """e_max per interval from (4-46) and (4-47) at the support points; x (nx, ns), u (3, nc).

    ``estimate="residual"`` is (4-46) literally: |dX/dtau - (h/2) f| at the support points.
    ``"integrated"`` integrates that residual from the interval start (Patterson, Hager & Rao
    2015, GPOPS-II): |X(-1) + (h/2) int f - X| at the support points, i.e. the difference between
    the state polynomial and the model integrated from the interval's first point with the
    interpolated controls, the local state error the tolerance is meant to bound.

    Why ``integrated`` is the default: the residual is the error of the *derivative* of the state
    polynomial, and it peaks at the interval's non-collocated end tau = +1, where dX/dtau is an
    extrapolation of the N_k collocated slopes. Near the non-smooth points of the 10-state
    solution (S4: the thrust-rate controls (4-17) switch from their bounds to a singular arc,
    so the thrust states have corners, and the rate controls ring at the NLP tolerance on the
    singular arcs), the residual at tau = +1 stays 10-100x above the state error, neither a higher
    degree (4-50) nor a subdivision (4-51) brings it down quickly, and the mesh cycles between
    both until the iteration limit (measured on S4: residual 2.8e-6 at tau = +1 of a degree-12
    interval whose integrated error, and whose error against ``solve_ivp`` at rtol 1e-12, was
    3.3e-8). The integrated error matches that ``solve_ivp`` error to two digits on every interval
    checked and stays finite across a control switch inside an interval (bang-bang arcs of
    (4-20), minimum time (3-48)).
    """
    out = []
    tmax, rmax = problem.thrust_limits, problem.limits.yaw_rate_rad_s
    for k, seg in enumerate(grid.segments):
        xs, us = _segment_values(grid, seg, k, x, u)
        local = _local_matrices(seg)
        xh = xs @ local.state.T
        uh = us @ local.control.T
        f = np.asarray(dynamics(structure, xh, uh, problem.current))
        norm = (1.0 + np.max(np.abs(xs), axis=1))[:, None]
        if estimate == "integrated":
            integral = xs[:, :1] + seg.half * tf * (f @ local.integral.T)
            resid = np.abs(integral - xh) / norm
        else:
            dxh = (xs @ local.derivative.T) @ local.state.T
            resid = np.abs(dxh - seg.half * tf * f) / norm
        # (4-47) on the state path constraints only: controls exist at the collocation points,
        # where their bounds hold; their interpolant between them is no trajectory
        viol = [np.abs(xh[6:7]) / rmax - 1.0]
        if structure.ten_state:
            viol.append(np.abs(xh[7:10]) / tmax[:, None] - 1.0)
        for zone in problem.no_fly_zones:
            dist = np.linalg.norm(xh[:3] - zone.center[:, None], axis=0)
            viol.append((1.0 - dist / zone.radius_m)[None, :])
        path = float(max(0.0, max(float(np.max(v)) for v in viol)))
        m = int(np.argmax(np.max(resid, axis=1)))
        _, kappa = _curvature(seg, xs[m])
        ratio = float(np.max(kappa) / max(float(np.mean(kappa)), 1e-300))
        dyn = float(np.max(resid))
        out.append(IntervalError(max(dyn, path), dyn, path, m, ratio))
    return out


def _split_points(seg: Segment, xm: FloatArray, n_sub: int) -> FloatArray:
    """Interior breakpoints (in s) of ``n_sub`` subintervals with density rho = c kappa^(1/3)
    (4-52)-(4-55)."""
    tau, kappa = _curvature(seg, xm, n_fine=200)
    rho = np.cbrt(kappa) + 1e-3 * max(float(np.max(np.cbrt(kappa))), 1e-12)
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * np.diff(tau))])
    cdf /= cdf[-1]  # (4-53), (4-54)
    cuts = np.interp(np.arange(1, n_sub) / n_sub, cdf, tau)  # (4-55)
    return seg.to_s(cuts)


def refine(
    grid: Grid, errors: list[IntervalError], x: FloatArray, settings: MeshSettings
) -> Grid | None:
    """The next mesh, or None when every interval meets the tolerance."""
    eps = settings.tolerance
    if all(err.max_error <= eps for err in errors):
        return None
    breaks: list[float] = [0.0]
    degrees: list[int] = []
    for seg, err in zip(grid.segments, errors):
        if err.max_error <= eps:
            breaks.append(seg.s1)
            degrees.append(seg.n_colloc)
            continue
        orders = max(1, math.ceil(math.log10(err.max_error) - math.log10(eps)))
        grown = seg.n_colloc + orders + settings.degree_increment  # (4-50)
        if err.curvature_ratio < settings.max_curvature_ratio and grown <= settings.max_degree:
            breaks.append(seg.s1)
            degrees.append(grown)
            continue
        n_sub = max(2, settings.subdivision_factor * orders)  # (4-51)
        if settings.keep_points_on_split:  # no fewer points than the degree (4-50) asked for
            n_sub = max(n_sub, math.ceil(grown / settings.min_degree))
        n_sub = min(n_sub, settings.max_subintervals)
        xm = x[err.component, seg.offset : seg.offset + seg.support.size]
        cuts = _split_points(seg, xm, n_sub)
        breaks.extend(cuts.tolist())
        breaks.append(seg.s1)
        degrees.extend([settings.min_degree] * n_sub)
    b = np.array(breaks)
    b[-1] = 1.0
    return Grid.radau(b, tuple(degrees))
