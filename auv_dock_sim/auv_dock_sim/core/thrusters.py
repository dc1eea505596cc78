"""Thrusters of the Flinders AUV (thesis 3.1.2, Fig. 3.1; docs/design.md §4): allocation of the
generalised command, saturation, first-order lag, and the thrust mapping tau_c = L_c U (3-16).

Thrusters, in this order: main propeller (surge force), lateral tunnel pair fore/aft (sway forces:
yaw moment, and a sway force unless the pair's thrusts cancel), vertical tunnel pair fore/aft (heave
forces: heave, and a pitch moment unless balanced). All act on the body's x axis.

The controller commands the generalised thrust (Tu, Tw, Tr) of the reduced model (3-19)/(3-21); the
allocation solves for the five thrusts that give it with zero sway force and the pitch moment of the
vehicle's pitch hold (below), each thruster then saturates at its own limit (about twice the
planner's bounds, thesis 4.6.5) and follows its command with a first-order lag.

Pitch hold: the thesis's vehicle keeps roll and pitch small with its control surfaces (3.1.2), which
is what lets the planner ignore them. With Prestero's Munk moment the bare REMUS-like hull is
pitch-unstable at docking speeds (the Munk moment ~24 u w exceeds the metacentric stiffness
W BG = 5.9 N m/rad near 0.5 m/s once the heave loop holds depth), so the vehicle's own low-level loop
adds the pitch moment M = -k_theta theta - k_q q through the vertical pair (gains in
``sim.thrusters.pitch_hold``). It is part of the simulated vehicle, not of the docking controller.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .sim_params import SimVehicleParams

__all__ = ["N_THRUSTERS", "ThrusterLayout"]

#: main, lateral fore, lateral aft, vertical fore, vertical aft
N_THRUSTERS = 5


@dataclass(frozen=True, slots=True)
class ThrusterLayout:
    """Positions on x_b (m), saturations (N) and the lag time constant (s) of the five thrusters."""

    lateral_fore_x_m: float
    lateral_aft_x_m: float
    vertical_fore_x_m: float
    vertical_aft_x_m: float
    max_thrust_n: tuple[float, float, float, float, float]
    time_constant_s: float
    pitch_stiffness_nm_rad: float = 0.0
    pitch_damping_nm_s_rad: float = 0.0

    @classmethod
    def from_params(cls, p: SimVehicleParams) -> ThrusterLayout:
        """The layout of a vehicle's ``sim.thrusters`` section."""
        return cls(
            p.lateral_fore_x_m,
            p.lateral_aft_x_m,
            p.vertical_fore_x_m,
            p.vertical_aft_x_m,
            (
                p.main_max_thrust_n,
                p.lateral_max_thrust_n,
                p.lateral_max_thrust_n,
                p.vertical_max_thrust_n,
                p.vertical_max_thrust_n,
            ),
            p.thruster_time_constant_s,
            p.pitch_hold_stiffness_nm_rad,
            p.pitch_hold_damping_nm_s_rad,
        )

    def allocation_matrix(self) -> NDArray[np.float64]:
        """L_c of (3-16), (6, 5): tau = L_c U for thrusts U (N). A sway force T at x gives the yaw
        moment x T; a heave force T at x gives the pitch moment -x T (FRD axes)."""
        lc = np.zeros((6, N_THRUSTERS))
        lc[0, 0] = 1.0
        lc[1, 1] = lc[1, 2] = 1.0
        lc[5, 1], lc[5, 2] = self.lateral_fore_x_m, self.lateral_aft_x_m
        lc[2, 3] = lc[2, 4] = 1.0
        lc[4, 3], lc[4, 4] = -self.vertical_fore_x_m, -self.vertical_aft_x_m
        return lc

    def allocate(self, tu: float, tw: float, tr: float, pitch: float = 0.0) -> list[float]:
        """Thrusts (unsaturated) giving surge force ``tu``, heave force ``tw``, yaw moment ``tr``
        and pitch moment ``pitch`` with zero sway force (the inverse of L_c on those five rows)."""
        lat = self.lateral_fore_x_m - self.lateral_aft_x_m
        xf, xa = self.vertical_fore_x_m, self.vertical_aft_x_m
        ver = xf - xa
        return [tu, tr / lat, -tr / lat, -(xa * tw + pitch) / ver, (xf * tw + pitch) / ver]

    def saturate(self, thrusts: Sequence[float]) -> list[float]:
        """Each thrust clipped at +- its saturation."""
        t0, t1, t2, t3, t4 = thrusts
        m0, m1, m2, m3, m4 = self.max_thrust_n
        return [
            min(max(t0, -m0), m0),
            min(max(t1, -m1), m1),
            min(max(t2, -m2), m2),
            min(max(t3, -m3), m3),
            min(max(t4, -m4), m4),
        ]

    def command(
        self, generalised: Iterable[float], theta: float = 0.0, q: float = 0.0
    ) -> list[float]:
        """Saturated thruster commands for a generalised command [Tu, Tw, Tr] (N, N, N m), with the
        pitch hold's moment for the pitch angle ``theta`` (rad) and rate ``q`` (rad/s)."""
        tu, tw, tr = map(float, generalised)
        pitch = -self.pitch_stiffness_nm_rad * theta - self.pitch_damping_nm_s_rad * q
        t = self.allocate(tu, tw, tr, pitch)
        # The vertical pair serves the pitch hold first: when a thruster would saturate, the heave
        # share is scaled down (rather than the pitch share clipped), so attitude is kept.
        m3, m4 = self.max_thrust_n[3], self.max_thrust_n[4]
        ver = self.vertical_fore_x_m - self.vertical_aft_x_m
        pf = min(max(-pitch / ver, -m3), m3)  # pitch shares of allocate()
        pa = min(max(pitch / ver, -m4), m4)
        hf, ha = t[3] + pitch / ver, t[4] - pitch / ver  # heave shares
        scale = 1.0
        if abs(hf + pf) > m3 and hf != 0.0:
            scale = max(0.0, (m3 - pf * math.copysign(1.0, hf)) / abs(hf))
        if abs(ha + pa) > m4 and ha != 0.0:
            scale = min(scale, max(0.0, (m4 - pa * math.copysign(1.0, ha)) / abs(ha)))
        t[3], t[4] = scale * hf + pf, scale * ha + pa
        return self.saturate(t)

    def wrench(self, thrusts: Sequence[float]) -> tuple[float, float, float, float, float, float]:
        """tau_c = L_c U (3-16): [X, Y, Z, K, M, N] of the thrusts U (N)."""
        t0, t1, t2, t3, t4 = thrusts
        return (
            t0,
            t1 + t2,
            t3 + t4,
            0.0,
            -self.vertical_fore_x_m * t3 - self.vertical_aft_x_m * t4,
            self.lateral_fore_x_m * t1 + self.lateral_aft_x_m * t2,
        )

    def generalised(self, thrusts: Sequence[float]) -> tuple[float, float, float]:
        """The (Tu, Tw, Tr) part of :meth:`wrench`: surge force, heave force, yaw moment."""
        x, _, z, _, _, n = self.wrench(thrusts)
        return x, z, n
