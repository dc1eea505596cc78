"""Discretisation grids of the pseudospectral methods on normalised time s = (t - t0)/(tf - t0).

One structure covers the three methods: a grid is a sequence of segments (mesh intervals); each
segment carries its support points (where the state polynomial (4-21)/(4-38) is defined), the
subset of them where the dynamics are collocated and the controls live, and the quadrature
weights at those points.

* global LGL (4-21)-(4-29) / CGL (4-30)-(4-37): one segment, every node collocated;
* multi-interval LGR (4-38)-(4-45): K segments, N_k LGR points collocated plus the non-collocated
  end point, which is the first point of the next segment (continuity (4-45) by shared variables).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from . import nodes

FloatArray = NDArray[np.float64]
Scheme = Literal["lgl", "cgl", "lgr"]


@dataclass(frozen=True)
class Segment:
    """One mesh interval [s0, s1] with local time tau in [-1, 1] (tau = (2 s - s0 - s1)/(s1 - s0)).

    Attributes
    ----------
    support : local support points of the state polynomial.
    n_colloc : the first ``n_colloc`` support points are collocation points.
    weights : quadrature weights (on [-1, 1]) at the collocation points.
    offset : index of the first support point in the grid's state-point array.
    """

    s0: float
    s1: float
    support: FloatArray
    n_colloc: int
    weights: FloatArray
    offset: int

    @property
    def half(self) -> float:
        """ds/dtau."""
        return 0.5 * (self.s1 - self.s0)

    def local(self, s: FloatArray) -> FloatArray:
        return (2.0 * np.asarray(s, dtype=float) - self.s0 - self.s1) / (self.s1 - self.s0)

    def to_s(self, tau: FloatArray) -> FloatArray:
        return self.s0 + self.half * (np.asarray(tau, dtype=float) + 1.0)


@dataclass(frozen=True)
class Grid:
    """A discretisation; ``mesh`` = (breakpoints, degrees) for LGR, ``(N,)`` for LGL/CGL."""

    scheme: Scheme
    segments: tuple[Segment, ...]

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def global_nodes(cls, scheme: Literal["lgl", "cgl"], n: int) -> Grid:
        """One interval with the N + 1 LGL (4-25) or CGL (4-33) nodes, all collocated."""
        t, w = nodes.lgl(n) if scheme == "lgl" else nodes.cgl(n)
        return cls(scheme, (Segment(0.0, 1.0, t, t.size, w, 0),))

    @classmethod
    def radau(cls, breakpoints: FloatArray, degrees: tuple[int, ...]) -> Grid:
        """K LGR intervals: breakpoints 0 = s_0 < ... < s_K = 1, N_k collocation points each."""
        b = np.asarray(breakpoints, dtype=float)
        if b.size != len(degrees) + 1 or b[0] != 0.0 or b[-1] != 1.0 or np.any(np.diff(b) <= 0):
            raise ValueError(f"bad LGR mesh: breakpoints {b}, degrees {degrees}")
        segments, offset = [], 0
        for k, n in enumerate(degrees):
            t, w = nodes.lgr(int(n))
            segments.append(
                Segment(float(b[k]), float(b[k + 1]), np.append(t, 1.0), int(n), w, offset)
            )
            offset += int(n)
        return cls("lgr", tuple(segments))

    # -- sizes and layout ---------------------------------------------------------------------
    @property
    def key(self) -> tuple[object, ...]:
        """Hashable structure (the NLP cache key)."""
        return (
            self.scheme,
            tuple((round(s.s0, 15), round(s.s1, 15), s.n_colloc) for s in self.segments),
        )

    @property
    def breakpoints(self) -> FloatArray:
        return np.array([self.segments[0].s0] + [s.s1 for s in self.segments])

    @property
    def degrees(self) -> tuple[int, ...]:
        """Collocation points per interval (N_k)."""
        return tuple(s.n_colloc for s in self.segments)

    @cached_property
    def s_state(self) -> FloatArray:
        """Normalised times of the state points (shared interval ends counted once)."""
        pts = [
            seg.to_s(
                seg.support[
                    : seg.support.size
                    - (0 if k == len(self.segments) - 1 or self.scheme != "lgr" else 1)
                ]
            )
            for k, seg in enumerate(self.segments)
        ]
        return np.concatenate(pts)

    @property
    def n_state(self) -> int:
        return int(self.s_state.size)

    @cached_property
    def colloc_index(self) -> NDArray[np.int64]:
        """State-point index of each collocation point."""
        return np.concatenate([seg.offset + np.arange(seg.n_colloc) for seg in self.segments])

    @property
    def n_colloc(self) -> int:
        return int(self.colloc_index.size)

    @cached_property
    def s_colloc(self) -> FloatArray:
        return self.s_state[self.colloc_index]

    @cached_property
    def quadrature(self) -> FloatArray:
        """Weights q_i in s at the collocation points: integral_0^1 g ds ~ sum q_i g(s_i)."""
        return np.concatenate([seg.half * seg.weights for seg in self.segments])

    @cached_property
    def differentiation(self) -> FloatArray:
        """(n_colloc, n_state) matrix of dX/ds at the collocation points ((4-26), (4-34), (4-41))."""
        d = np.zeros((self.n_colloc, self.n_state))
        row = 0
        for seg in self.segments:
            local = nodes.differentiation_matrix(seg.support)[: seg.n_colloc] / seg.half
            d[row : row + seg.n_colloc, seg.offset : seg.offset + seg.support.size] = local
            row += seg.n_colloc
        return d

    # -- evaluation between points ------------------------------------------------------------
    def segment_of(self, s: FloatArray) -> NDArray[np.int64]:
        """Index of the interval containing each s (left-closed; s = 1 in the last)."""
        b = self.breakpoints
        return np.clip(
            np.searchsorted(b, np.asarray(s, dtype=float), side="right") - 1,
            0,
            len(self.segments) - 1,
        )

    def state_interpolation(self, s: FloatArray) -> FloatArray:
        """(len(s), n_state): the piecewise state polynomial (4-21)/(4-38) at s."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        e = np.zeros((s.size, self.n_state))
        which = self.segment_of(s)
        for k, seg in enumerate(self.segments):
            rows = np.flatnonzero(which == k)
            if rows.size:
                e[np.ix_(rows, seg.offset + np.arange(seg.support.size))] = (
                    nodes.interpolation_matrix(seg.support, seg.local(s[rows]))
                )
        return e

    def control_interpolation(self, s: FloatArray) -> FloatArray:
        """(len(s), n_colloc): controls between collocation points. Global grids interpolate all
        nodes (4-21); LGR intervals interpolate their N_k LGR points, i.e. (4-40), which also
        extrapolates to the non-collocated end t_f."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        e = np.zeros((s.size, self.n_colloc))
        which = self.segment_of(s)
        row0 = np.cumsum([0] + [seg.n_colloc for seg in self.segments])
        for k, seg in enumerate(self.segments):
            rows = np.flatnonzero(which == k)
            if rows.size:
                e[np.ix_(rows, row0[k] + np.arange(seg.n_colloc))] = nodes.interpolation_matrix(
                    seg.support[: seg.n_colloc], seg.local(s[rows])
                )
        return e

    def between_points(self, per_gap: int, max_spacing: float = 1.0) -> FloatArray:
        """Equally spaced s values strictly between neighbouring state points: ``per_gap`` per
        gap, more where needed to keep them at most ``max_spacing`` apart (coarse meshes)."""
        s = self.s_state
        out = []
        for a, b in zip(s[:-1], s[1:]):
            n = max(per_gap, int(np.ceil((b - a) / max_spacing)) - 1)
            out.append(a + (b - a) * np.arange(1, n + 1) / (n + 1))
        return np.concatenate(out) if out else np.zeros(0)
