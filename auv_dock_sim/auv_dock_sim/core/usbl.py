"""USBL fixes of the docking station (thesis 5.4, (5-35); docs/design.md §11, §13).

The thesis models the perceived DS position, not the acoustic measurement: x_f = x_d (1 + delta),
delta ~ N(0, sigma(D_r)^2) per axis, sigma(D_r) = 4.1e-6 D_r^2 with D_r the range from the vehicle
to the true DS. :class:`UsblModel` draws that perceived position and expresses it as the fix the
vehicle's transceiver would report, (slant range, azimuth, elevation) in the body frame FRD, through
the forward model of :func:`auv_dock_guidance.core.estimation.position_to_fix`; the estimator's
inverse (:func:`~auv_dock_guidance.core.estimation.fix_to_position`) recovers the perceived position
exactly. The fix also carries the equivalent 1-sigma range and bearing noise of that position
covariance (for consumers that use a range/bearing model).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from auv_dock_guidance.core.estimation import (THESIS_NOISE_COEFFICIENT, fix_covariance,
                                               position_to_fix, relative_sigma)

__all__ = ["UsblFixSample", "UsblModel"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class UsblFixSample:
    """One simulated fix.

    Attributes
    ----------
    stamp_s : reception time (s).
    slant_range_m, azimuth_rad, elevation_rad : the fix (body frame FRD).
    range_noise_std_m : 1-sigma of the perceived position along the line of sight (m).
    bearing_noise_std_rad : RMS 1-sigma across the line of sight, divided by the range (rad).
    true_range_m : D_r, the range to the true station (m).
    perceived_position : (3,) x_f of (5-35) in {n} (m).
    """

    stamp_s: float
    slant_range_m: float
    azimuth_rad: float
    elevation_rad: float
    range_noise_std_m: float
    bearing_noise_std_rad: float
    true_range_m: float
    perceived_position: Array


class UsblModel:
    """Seeded generator of (5-35) fixes.

    Parameters
    ----------
    rng : the random generator (seeded by the caller).
    noise_coefficient : the 4.1e-6 of sigma(D_r) = c D_r^2 (1/m^2); 0 gives exact fixes.
    """

    def __init__(self, rng: np.random.Generator,
                 noise_coefficient: float = THESIS_NOISE_COEFFICIENT) -> None:
        if not noise_coefficient >= 0.0:
            raise ValueError(f"noise_coefficient must be >= 0, got {noise_coefficient}")
        self.rng = rng
        self.noise_coefficient = float(noise_coefficient)

    def fix(self, t: float, vehicle_position: Array, attitude: Array,
            station_position: Array) -> UsblFixSample:
        """The fix at time ``t`` (s) of the station at ``station_position`` (3,) in {n} (m) seen
        by a vehicle at ``vehicle_position`` (3,) with ``attitude`` (roll, pitch, yaw; rad)."""
        station = np.asarray(station_position, dtype=float)
        vehicle = np.asarray(vehicle_position, dtype=float)
        true_range = float(np.linalg.norm(station - vehicle))
        sigma = relative_sigma(true_range, self.noise_coefficient)
        delta = self.rng.standard_normal(3) * sigma
        perceived = station * (1.0 + delta)
        rho, az, el = position_to_fix(vehicle, attitude, perceived)
        cov = fix_covariance(station, true_range, self.noise_coefficient)
        los = (perceived - vehicle) / rho if rho > 0.0 else np.zeros(3)
        along = float(los @ cov @ los)
        across = max(float(np.trace(cov)) - along, 0.0)
        bearing = math.sqrt(0.5 * across) / rho if rho > 0.0 else 0.0
        return UsblFixSample(stamp_s=float(t), slant_range_m=rho, azimuth_rad=az,
                             elevation_rad=el, range_noise_std_m=math.sqrt(along),
                             bearing_noise_std_rad=bearing, true_range_m=true_range,
                             perceived_position=perceived)
