"""IDVD's exchange checks of the bounds and no-fly zones between the NLP's points.

The thesis checks the bounds (3-42) and the no-fly zones (3-43) at the N nodes only; between them a
thrust or yaw-rate peak can rise higher and the path can cut a sphere. Here the NLP also holds the
bounds at ``bound_check_points`` check points and the zones at ``nfz_points_per_zone`` points per
zone, all NLP parameters, placed from the last iterate (a semi-infinite constraint handled by
exchange: the checks follow the peaks from solve to solve), and a dense check of the plan decides
whether another pass is needed. Each sphere is inflated by the sagitta a chord between neighbouring
points can cut, so the path cannot pass between checks (README.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..problem import DockingProblem
from .inverse_dynamics import Profile

DENSE = np.linspace(0.0, 1.0, 1001)  # tau_bar grid of the checks between NLP points
#: the bounded quantities of (3-42) (fields of :class:`.inverse_dynamics.Profile`), in the order
#: of the ``limits`` NLP parameters
BOUNDED = ("Tu", "Tw", "Tr", "r")


@dataclass(frozen=True)
class Checks:
    """Where the NLP checks bounds between nodes and no-fly zones: tau_bar points (NLP parameters)
    placed from the previous iterate, and each sphere's inflation for the chords between them."""

    bound_tau: NDArray[np.float64]  # (bound_check_points,)
    nfz_tau: NDArray[np.float64]  # (zones, nfz_points_per_zone)
    nfz_margin: NDArray[np.float64]  # (zones,) m
    # Tu Tw Tr r: 0.1 % inside the bounds, so a peak that moves a little between passes stays
    # within them (one pass fewer on S1, two on S3, for 0.03 % of S3's arrival time)
    bound_scale: NDArray[np.float64] = field(default_factory=lambda: np.full(4, 1.0 - 1e-3))

    @classmethod
    def placeholder(cls, n_checks: int, n_nfz_points: int, n_zones: int) -> Checks:
        """Evenly spread points, for evaluating a guess before checks are placed from it."""
        spread = np.linspace(0.0, 1.0, max(n_checks, n_nfz_points))
        return cls(
            spread[:n_checks], np.tile(spread[:n_nfz_points], (n_zones, 1)), np.zeros(n_zones)
        )


def place_checks(
    problem: DockingProblem,
    profile: Profile,
    peaks: Peaks,
    n_checks: int,
    n_nfz_points: int,
    window_margin_m: float,
) -> Checks:
    """``n_checks`` bound and ``n_nfz_points`` per-zone check points for the next solve from the
    dense ``profile`` of the current iterate and its bound ``peaks``.

    Bounds: the highest local peaks of |Tu|, |Tw|, |Tr|, |r| over their bounds. No-fly zones:
    points spread over the stretch of path within ``window_margin_m`` of each sphere (around the
    closest approach if none is), each sphere inflated by the sagitta R - sqrt(R^2 - s^2/4) of the
    longest chord s between its points (times 1.5, as the path moves during the solve).
    """
    n_zones = len(problem.no_fly_zones)
    order = np.argsort(-peaks.ratio, kind="stable")
    chosen = list(dict.fromkeys(peaks.tau[order].tolist()))[:n_checks]
    filler = np.linspace(0.0, 1.0, n_checks + 2)[1:-1]
    bound_tau = np.sort(np.concatenate([chosen, filler[len(chosen) :]]))

    nfz_tau = np.zeros((n_zones, n_nfz_points))
    margins = np.zeros(n_zones)
    if n_zones:
        steps = [np.diff(c) for c in profile.pos]
        chords = np.sqrt(steps[0] ** 2 + steps[1] ** 2 + steps[2] ** 2)
        arc = np.concatenate([[0.0], np.cumsum(chords)])
    for m, zone in enumerate(problem.no_fly_zones):
        gap = _distances(profile, zone.center) - zone.radius_m
        near = np.flatnonzero(gap < window_margin_m)
        if near.size:
            s0, s1 = arc[near[0]], arc[near[-1]]
        else:
            s0 = s1 = arc[int(np.argmin(gap))]
        s0 = max(s0 - window_margin_m, 0.0)
        s1 = min(s1 + window_margin_m, arc[-1])
        window = np.linspace(s0, s1, n_nfz_points)
        nfz_tau[m] = np.interp(window, arc, DENSE)
        half = min(1.5 * (s1 - s0) / (n_nfz_points - 1) / 2.0, zone.radius_m)
        margins[m] = zone.radius_m - math.sqrt(zone.radius_m**2 - half**2)
    return Checks(bound_tau, nfz_tau, margins)


def bound_vector(problem: DockingProblem) -> NDArray[np.float64]:
    """[Tu_max, Tw_max, Tr_max, r_max] of (3-42), in the order of :data:`BOUNDED`."""
    return np.append(problem.thrust_limits, problem.limits.yaw_rate_rad_s)


@dataclass(frozen=True)
class Peaks:
    """Local maxima of |Tu|, |Tw|, |Tr|, |r| between the start and the dock."""

    tau: NDArray[np.float64]  # tau_bar of each peak
    ratio: NDArray[np.float64]  # |value| / bound there
    quantity: NDArray[np.int64]  # index into BOUNDED


def bound_peaks(
    problem: DockingProblem, profile: Profile, at: Callable[[NDArray[np.float64]], Profile]
) -> Peaks:
    """The dense ``profile``'s local maxima, each moved to the vertex of the parabola through its
    three samples and evaluated there with ``at`` (a peak can sit between dense samples, just
    beside a check point that holds it at the bound)."""
    h = DENSE[1] - DENSE[0]
    rows = np.abs(np.stack([getattr(profile, name) for name in BOUNDED]))  # (4, K)
    # candidates per quantity: the interior samples 1..K-2, then the end (a peak if rising there)
    peak = np.empty((len(BOUNDED), rows.shape[1] - 1), dtype=bool)
    peak[:, :-1] = (rows[:, 1:-1] > rows[:, :-2]) & (rows[:, 1:-1] >= rows[:, 2:])
    peak[:, -1] = rows[:, -1] > rows[:, -2]
    which, i = np.nonzero(peak)  # quantity-major, each one's peaks in tau order, the end last
    i = i + 1
    inner = i < rows.shape[1] - 1
    q, k = which[inner], i[inner]
    before, at_peak, after = rows[q, k - 1], rows[q, k], rows[q, k + 1]
    curvature = np.minimum(before - 2.0 * at_peak + after, -1e-300)
    tau = np.ones(i.size)
    tau[inner] = DENSE[k] + h * 0.5 * (before - after) / curvature
    tau = np.clip(tau, 0.0, 1.0)
    which = which.astype(np.int64)
    if tau.size == 0:
        return Peaks(tau, np.zeros(0), which)
    exact = at(tau)
    values = np.abs(np.stack([np.atleast_1d(getattr(exact, name)) for name in BOUNDED]))
    ratio = values[which, np.arange(tau.size)] / bound_vector(problem)[which]
    return Peaks(tau, ratio, which)


@dataclass(frozen=True)
class DenseCheck:
    """What the dense check of a plan found."""

    excess: NDArray[np.float64]  # (4,) peak |Tu|, |Tw|, |Tr|, |r| over its bound (BOUNDED order)
    depth: NDArray[np.float64]  # (zones,) how deep the path enters each no-fly zone (m, <= 0 out)

    def violations(self, rel_tol: float = 1e-6, nfz_tol_m: float = 1e-6) -> str:
        """The findings in words ("" if nothing is violated)."""
        out = [
            f"{name} exceeds its bound by {100 * (e - 1):.3f} %"
            for name, e in zip(BOUNDED, self.excess)
            if e > 1.0 + rel_tol
        ]
        out += [f"the path enters a no-fly zone by {d:.3f} m" for d in self.depth if d > nfz_tol_m]
        return "; ".join(out)


def dense_check(problem: DockingProblem, profile: Profile, peaks: Peaks) -> DenseCheck:
    """Peaks of |Tu|, |Tw|, |Tr|, |r| over their bounds after the start (the dense samples and the
    refined ``peaks``), and how deep the path enters each no-fly zone."""
    excess = np.array([np.max(np.abs(getattr(profile, k)[1:])) for k in BOUNDED]) / bound_vector(
        problem
    )
    np.maximum.at(excess, peaks.quantity, peaks.ratio)
    depth = np.array(
        [zone.radius_m - np.min(_distances(profile, zone.center)) for zone in problem.no_fly_zones]
    )
    return DenseCheck(excess, depth)


def _distances(profile: Profile, center: NDArray[np.float64]) -> NDArray[np.float64]:
    """|P - center| at each of the profile's points (``np.linalg.norm(pos - center, axis=1)`` to
    the bit, without stacking the coordinates)."""
    x, y, z = profile.pos
    out: NDArray[np.float64] = np.sqrt(
        (x - center[0]) ** 2 + (y - center[1]) ** 2 + (z - center[2]) ** 2
    )
    return out
