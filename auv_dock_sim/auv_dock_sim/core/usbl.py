"""The USBL sensor of the simulated vehicle: fixes of the docking station's transponder (thesis 5.4,
(5-35); docs/design.md §11, §13).

Ping schedule. The transceiver interrogates every ``period_s`` from ``first_fix_s`` on (at the
first simulation step at or after each ping time). A ping is answered only within ``max_range_m``
and then still not with probability ``dropout`` (lost replies). A fix is measured with the
vehicle's pose at the ping, stamped with the ping time and *delivered* after the two-way acoustic
travel time 2 D_r / c plus ``processing_delay_s``: the estimator has to apply it at its stamp.

Noise, one of two forms (they exclude each other):

* (5-35), the thesis's, which perturbs the DS position itself, per axis and relative to its
  coordinates in {n}: x_f = x_d (1 + delta), delta ~ N(0, sigma(D_r)^2), sigma(D_r) = c D_r^2
  (``noise_coefficient``); the perceived position is then expressed as the fix.
* range + bearing, as USBL data sheets quote it: the slant range with a 1-sigma of
  ``range_sigma_fraction`` x D_r, azimuth and elevation each with ``bearing_sigma_deg``.

A fraction ``outlier_rate`` of the replies are gross outliers (multipath: the reply took a longer
path): the range stretched by a factor uniform in :data:`OUTLIER_RANGE_FACTOR` and both bearings
off by up to :data:`OUTLIER_BEARING_DEG`.

Geometry. The fix is (slant range, azimuth about +z_b from x_b, elevation positive below the
x_b-y_b plane) in the body frame FRD. This module computes it with its own forward geometry
(scipy's :class:`~scipy.spatial.transform.Rotation`, zyx Euler angles), independently of the
estimator's inverse (:func:`auv_dock_guidance.core.estimation.fix_to_position`), so that an error
in either would show between the simulator and the estimator instead of cancelling out.

Random streams. The (5-35) noise comes from the generator the caller seeds, one standard normal
triple per ping, as before the sensor had latency, dropouts and outliers; the events (dropout,
outlier, range + bearing noise) draw from a second stream spawned from it, a fixed number of draws
per ping, so switching one feature on does not reshuffle the others.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from auv_dock_guidance.core.config import UsblSettings

__all__ = [
    "OUTLIER_BEARING_DEG",
    "OUTLIER_RANGE_FACTOR",
    "UsblFixSample",
    "UsblSensor",
    "UsblSettings",
    "body_fix",
]

Array = NDArray[np.float64]

#: A multipath outlier's range is the true one times a factor uniform in this interval.
OUTLIER_RANGE_FACTOR = (1.05, 1.5)
#: A multipath outlier's azimuth and elevation are off by up to this much each (deg, uniform).
OUTLIER_BEARING_DEG = 20.0


@dataclass(frozen=True)
class UsblFixSample:
    """One simulated fix.

    Attributes
    ----------
    stamp_s : the ping time (s), at which the fix was measured.
    delivery_s : when the transceiver delivers it (s): stamp + travel time + processing.
    slant_range_m, azimuth_rad, elevation_rad : the fix (body frame FRD at the ping).
    range_noise_std_m : 1-sigma range noise (m): along the line of sight for (5-35).
    bearing_noise_std_rad : 1-sigma bearing noise (rad): for (5-35) the RMS across the line of
        sight divided by the range.
    true_range_m : D_r, the range to the true station at the ping (m).
    perceived_position : (3,) the station position the fix puts in {n} with the true pose (m).
    outlier : the reply was a simulated multipath outlier.
    """

    stamp_s: float
    delivery_s: float
    slant_range_m: float
    azimuth_rad: float
    elevation_rad: float
    range_noise_std_m: float
    bearing_noise_std_rad: float
    true_range_m: float
    perceived_position: Array
    outlier: bool = False


def _body_to_ned(attitude: Array) -> Rotation:
    roll, pitch, yaw = (float(a) for a in attitude)
    return Rotation.from_euler("ZYX", [yaw, pitch, roll])


def body_fix(vehicle_position: Array, attitude: Array, target: Array) -> tuple[float, float, float]:
    """(slant range (m), azimuth (rad), elevation (rad)) of ``target`` (3,) in {n} seen from a
    transceiver at ``vehicle_position`` (3,) with ``attitude`` (roll, pitch, yaw; rad)."""
    rel = np.asarray(target, dtype=float) - np.asarray(vehicle_position, dtype=float)
    x, y, z = _body_to_ned(attitude).inv().apply(rel)
    rho = math.sqrt(x * x + y * y + z * z)
    if rho == 0.0:
        return 0.0, 0.0, 0.0
    return rho, math.atan2(y, x), math.asin(max(-1.0, min(1.0, z / rho)))


def _ned_position(
    vehicle_position: Array, attitude: Array, rho: float, az: float, el: float
) -> Array:
    los = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    return np.asarray(vehicle_position, dtype=float) + rho * _body_to_ned(attitude).apply(los)


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


class UsblSensor:
    """Seeded USBL transceiver (module docstring).

    Parameters
    ----------
    settings : the sensor model.
    rng : the generator of the (5-35) noise (seeded by the caller); the event stream is spawned
        from it.
    """

    def __init__(self, settings: UsblSettings, rng: np.random.Generator) -> None:
        self.settings = settings
        self.rng = rng
        self._events = rng.spawn(1)[0]
        self._next_ping = settings.first_fix_s
        self._pending: list[tuple[float, int, UsblFixSample]] = []
        self._pings = 0
        #: counters of what the sensor did (for reports and tests)
        self.pings = self.dropouts = self.out_of_range = self.outliers = 0

    @property
    def pending(self) -> int:
        """Fixes measured but not yet delivered."""
        return len(self._pending)

    def poll(
        self, t: float, vehicle_position: Array, attitude: Array, station_position: Array
    ) -> list[UsblFixSample]:
        """Advance to time ``t`` (s): ping from the true pose when a ping is due, and return the
        fixes delivered by ``t`` in delivery order (call once per simulation step)."""
        if t >= self._next_ping - 1e-9:
            self._next_ping += self.settings.period_s
            sample = self.measure(t, vehicle_position, attitude, station_position)
            if sample is not None:
                heapq.heappush(self._pending, (sample.delivery_s, self.pings, sample))
        out = []
        while self._pending and self._pending[0][0] <= t + 1e-9:
            out.append(heapq.heappop(self._pending)[2])
        return out

    def measure(
        self, t: float, vehicle_position: Array, attitude: Array, station_position: Array
    ) -> UsblFixSample | None:
        """One ping at ``t`` (s): the fix of the transponder at ``station_position`` (3,) in {n}
        seen from ``vehicle_position`` (3,) with ``attitude`` (roll, pitch, yaw; rad), or None when
        no reply comes back (out of range, dropout)."""
        s = self.settings
        self.pings += 1
        station = np.asarray(station_position, dtype=float)
        vehicle = np.asarray(vehicle_position, dtype=float)
        true_range = float(np.linalg.norm(station - vehicle))
        # fixed draws per ping: dropout, outlier, 3 noise, 3 outlier shape on the event stream;
        # the (5-35) triple on the caller's
        u_drop, u_out = self._events.random(2)
        noise = self._events.standard_normal(3)
        shape = self._events.random(3)
        delta = None if s.range_bearing else self.rng.standard_normal(3)
        if true_range > s.max_range_m:
            self.out_of_range += 1
            return None
        if u_drop < s.dropout:
            self.dropouts += 1
            return None
        if s.range_bearing:
            assert s.range_sigma_fraction is not None and s.bearing_sigma_deg is not None
            rho0, az0, el0 = body_fix(vehicle, attitude, station)
            range_std = s.range_sigma_fraction * true_range
            bearing_std = math.radians(s.bearing_sigma_deg)
            rho = max(rho0 + range_std * noise[0], 0.0)
            az = _wrap(az0 + bearing_std * noise[1])
            el = max(-0.5 * math.pi, min(0.5 * math.pi, el0 + bearing_std * noise[2]))
        else:
            sigma = s.coefficient * true_range * true_range
            assert delta is not None
            perceived = station * (1.0 + delta * sigma)
            rho, az, el = body_fix(vehicle, attitude, perceived)
            range_std, bearing_std = self._thesis_stds(
                station, vehicle, perceived, true_range, sigma, rho
            )
        outlier = bool(u_out < s.outlier_rate)
        if outlier:
            self.outliers += 1
            lo, hi = OUTLIER_RANGE_FACTOR
            spread = math.radians(OUTLIER_BEARING_DEG)
            rho *= lo + (hi - lo) * shape[0]
            az = _wrap(az + spread * (2.0 * shape[1] - 1.0))
            el = max(-0.5 * math.pi, min(0.5 * math.pi, el + spread * (2.0 * shape[2] - 1.0)))
        return UsblFixSample(
            stamp_s=float(t),
            delivery_s=float(t) + s.latency_s(true_range),
            slant_range_m=rho,
            azimuth_rad=az,
            elevation_rad=el,
            range_noise_std_m=range_std,
            bearing_noise_std_rad=bearing_std,
            true_range_m=true_range,
            perceived_position=_ned_position(vehicle, attitude, rho, az, el),
            outlier=outlier,
        )

    @staticmethod
    def _thesis_stds(
        station: Array,
        vehicle: Array,
        perceived: Array,
        true_range: float,
        sigma: float,
        rho: float,
    ) -> tuple[float, float]:
        """The (5-35) covariance diag((x_d sigma)^2) as 1-sigma along the line of sight and the
        RMS across it over the range (the range + bearing equivalent of the fix)."""
        cov = np.diag((station * sigma) ** 2)
        if rho <= 0.0:
            return 0.0, 0.0
        los = (perceived - vehicle) / rho
        along = float(los @ cov @ los)
        across = max(float(np.trace(cov)) - along, 0.0)
        return math.sqrt(along), math.sqrt(0.5 * across) / rho
