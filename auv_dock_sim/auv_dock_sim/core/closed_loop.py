"""One control step of the simulated plant, shared by the SITL runner (:func:`.sitl.simulate_plan`)
and the stepped simulator behind ``vehicle_sim`` (:meth:`.simulator.Simulator.step`)
(docs/design.md §4): allocate the held thrust command to the thrusters (with the pitch hold) at
the present state, integrate the 6-DoF plant over one control period (RK4, ``substeps``), check
for divergence, and detect the arrival at the funnel with the state interpolated on the mouth
plane (:class:`.docking.ArrivalDetector`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from .docking import Arrival, ArrivalDetector
from .vehicle import SimulatedVehicle

__all__ = ["MAX_PITCH_RAD", "PlantStepper"]

#: |pitch| at or beyond which the vehicle counts as diverged (80 deg: tumbling, far outside the
#: docking envelope; the pitch hold keeps it within a few degrees, docs/design.md §4).
MAX_PITCH_RAD = 1.4


class PlantStepper:
    """The plant state ``x`` (17 floats: 6-DoF state and 5 thruster states) stepped at ``dt``
    under a command held over each step (zero-order hold).

    Attributes
    ----------
    x : the plant state now; k : steps taken (time ``t`` = k dt).
    detector : the mouth plane judged against (replace it for a moving station).
    arrival : the first crossing of the mouth plane (None before).
    diverged : the last step gave a non-finite state or a pitch beyond :data:`MAX_PITCH_RAD`.
    """

    __slots__ = ("vehicle", "dt", "substeps", "detector", "x", "k", "arrival", "diverged")

    def __init__(
        self,
        vehicle: SimulatedVehicle,
        x0: list[float],
        dt: float,
        substeps: int,
        detector: ArrivalDetector,
    ) -> None:
        self.vehicle, self.dt, self.substeps, self.detector = vehicle, dt, substeps, detector
        self.x = x0
        self.k = 0
        self.arrival: Arrival | None = None
        self.diverged = False

    @property
    def t(self) -> float:
        """Time of ``x`` (s)."""
        return self.k * self.dt

    def step(self, thrust: Iterable[float], current: Sequence[float]) -> list[float]:
        """Advance one step under the generalised ``thrust`` [Tu, Tw, Tr] (N, N, N m) in the
        ``current`` (3 floats, m/s in {n}); returns the thruster command (5 floats, N) after
        allocation and saturation. Sets :attr:`diverged`, else :attr:`arrival` at the first
        step that reaches the mouth plane."""
        x_prev, t = self.x, self.k * self.dt
        thrusts = self.vehicle.layout.command(thrust, x_prev[4], x_prev[10])
        x = self.vehicle.step(t, x_prev, thrusts, current, self.dt, self.substeps)
        self.x = x
        self.k += 1
        if not (math.isfinite(sum(x)) and abs(x[4]) < MAX_PITCH_RAD):
            self.diverged = True
        elif self.arrival is None and self.detector.reached(x):
            t_arr, state = self.detector.crossing(x_prev, x, t, self.dt)
            self.arrival = Arrival(t_arr, state, self.k)
        return thrusts
