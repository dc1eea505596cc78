"""Docking-station (DS) position from USBL fixes and the vehicle's navigation state (thesis 5.4,
(5-35); docs/design.md §11).

Measurement geometry. A USBL fix is a slant range and two bearings measured by the vehicle's
transceiver in the body frame {b} (FRD): azimuth about +z_b from the x_b axis, elevation positive
below the x_b-y_b plane. The line of sight in {b} is

    d_b = [cos(el) cos(az), cos(el) sin(az), sin(el)],

and the transponder (the DS) sits at p_DS = p + rho R_b^n(phi, theta, psi) d_b in {n} (NED), with p
the vehicle's position and R_b^n the rotation of (3-3). The transceiver is taken at the body origin
(a lever arm would add R_b^n l_b). :func:`position_to_fix` is the forward model, :func:`fix_to_position`
its inverse; they round-trip exactly (tests).

Noise model (5-35). The thesis perturbs the DS position itself, per axis and relative to its
coordinates in {n}: x_f = x_d (1 + delta), delta ~ N(0, sigma(D_r)^2), sigma(D_r) = 4.1e-6 D_r^2, D_r
the range to the true DS. Read literally (and as docs/design.md §11 does), each axis gets its own delta, so
the fix's position covariance is diagonal, Sigma = diag((x_d sigma)^2, (y_d sigma)^2, (z_d sigma)^2):
at 40 m about 1.2 m north, 0.5 m east, 0.07 m down for the S5 station (180, 70, 11) m. The
estimator does not know x_d or D_r; it uses the fix's own position and slant range in their place
(first-order exact for small delta). The model depends on where the {n} origin is, as the thesis's
does; ``min_sigma_m`` floors each axis so that a station near the origin is not believed exactly.

Range + bearing noise (beyond the thesis; ``noise_model: range_bearing``). What USBL data sheets
quote: a slant-range 1-sigma of ``range_sigma_fraction`` x rho and an azimuth / elevation 1-sigma of
``bearing_sigma_deg``. The position covariance is the first-order propagation through
:func:`fix_to_position`, J diag(sigma_rho^2, sigma_az^2, sigma_el^2) J^T with J = R_b^n(attitude)
[d_b, rho dd_b/daz, rho dd_b/del] (:func:`range_bearing_covariance`): long along the line of sight
only by the range error, wide across it by rho sigma_bearing, and independent of where the {n}
origin is. The covariance the filter uses for a fix is the one :meth:`DockEstimator.update` returns
and the one the node publishes the fused result of.

Filter. A linear Kalman filter with the fix position as a direct measurement, H = [I3 0], and a
Joseph-form covariance update, over one of two motion models (``motion_model``):

* ``static`` (the default): the DS is static or drifts slowly. State x = p_DS (3), transition
  x <- x, process noise a random walk of q = ``process_noise_m2_s`` (m^2/s per axis, 0 = static
  station): P <- P + q dt I3. With q = 0 the filter is an information filter of successive fixes
  (their information-weighted mean).
* ``constant_velocity``: a station towed behind a ship, at a (nearly) constant horizontal
  velocity. State x = [p_n, p_e, p_d, v_n, v_e] (5; the depth stays constant, no vertical
  velocity), transition p <- p + v dt, F(dt) = [[I3, dt E], [0, I2]] with E = [[1, 0], [0, 1],
  [0, 0]]. Process noise: the discrete white-noise-acceleration model of power spectral density
  a = ``acceleration_noise_m2_s3`` (m^2/s^3) on each horizontal axis, a [[dt^3/3, dt^2/2],
  [dt^2/2, dt]] on (p_i, v_i) for i = n, e, plus the random walk q dt on the three position
  axes; P <- F P F^T + Q(dt). A filter starts (on the first fix of a lock or a relock, or on the
  prior) with the velocity 0 +- ``velocity_prior_sigma_m_s`` per horizontal axis, uncorrelated
  with the position; the fixes after it give it a velocity.

:attr:`DockEstimator.position` and :attr:`~DockEstimator.covariance` are the estimate at the last
accepted fix (:attr:`~DockEstimator.stamp_s`); :meth:`~DockEstimator.position_at` and
:meth:`~DockEstimator.covariance_at` predict them to a later time (for the constant-velocity
model with the velocity's uncertainty and the acceleration noise), and
:attr:`~DockEstimator.velocity` is the velocity estimate (None for the static model). Gating,
for both models: the squared Mahalanobis distance of the 3-DoF position innovation against the
chi-square quantile of 3 degrees of freedom at ``gate_probability``. Rejected inputs leave the
estimate untouched and come back with a reason and a category (:data:`REJECTION_CATEGORIES`,
counted in :class:`EstimatorStats`):

* ``plausibility``, applied to every fix, the first included: non-finite values; a slant range
  outside [``min_range_m``, ``max_range_m``]; an azimuth outside [-pi, pi] or an elevation outside
  [-pi/2, pi/2] as transmitted; reported noise standard deviations (when the fix carries them)
  that are negative, non-finite or above ``max_range_noise_std_m`` / ``max_bearing_noise_std_deg``;
  a resulting station depth outside [``min_station_depth_m``, ``max_station_depth_m``].
  Out-of-range bearings are rejected, not wrapped: a transceiver reports its principal values
  (the forward model :func:`position_to_fix` gives azimuth in (-pi, pi] and elevation in
  [-pi/2, pi/2]), so 100 rad is not another name of a valid bearing but a corrupt message (or
  degrees sent as radians: 45 deg read as 45 rad wraps to a plausible-looking 1.02 rad pointing
  the wrong way, which the later gates could not tell from a real bearing). A slack of
  :data:`ANGLE_SLACK_RAD` admits float32 renderings of pi and pi/2.
* ``stale``: older than ``max_fix_age_s`` at processing time.
* ``out-of-order``: a stamp not after the last accepted fix.
* ``no-navigation``: no finite navigation state within ``max_navigation_lag_s`` of the fix.
* ``gate``: the chi-square outlier gate.

Lock and re-lock (beyond the thesis, which initialises on its first fix and never rejects one). A
set of fixes is *mutually consistent* when a fresh filter run over them (in stamp order, predicted
by the motion model between their stamps, from the velocity prior for ``constant_velocity``) has a
sum of squared normalised innovations within the chi-square quantile of 3 (n - 1) degrees of
freedom at ``gate_probability`` (for a static station this sum is the weighted least-squares
residual of the n fixes about their fused position; under ``constant_velocity`` the velocity prior
makes the fresh filter proper from its first fix, so the same quantile applies). The run of
candidate fixes is kept mutually consistent by dropping its oldest members when a new one does not
fit. Without an estimate (no prior), the filter initialises on ``lock_fixes`` mutually consistent
plausible fixes (the fixes before are *held*); the default 1 initialises on the first plausible
fix, as the thesis does, because S5 has a fix only every 40 s (three per mission) and a delayed
first estimate would delay the first plan. Once the filter runs, a plausible but wrong first fix
(or prior) would make the gate reject every good fix after it, so ``relock_after`` (default 3; 0 =
never) consecutive gate-rejected fixes that are mutually consistent re-initialise the filter on
them (counted as a relock and said in the update's reason). A fix the gate accepts ends the run;
fixes rejected for other reasons neither extend nor end it. Random outliers are not consistent with
each other and never re-lock the filter; a persistent, self-consistent offset does (the station
moved, or the first lock was wrong).
"""

from __future__ import annotations

import bisect
import math
from collections import deque
from dataclasses import asdict, dataclass, field
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation, Slerp
from scipy.special import gammaincinv

from .config import (
    ANGLE_DEG,
    DEPTH_M,
    DIFFUSION_M2_S,
    DISTANCE_M,
    DURATION_S,
    NOISE_COEFFICIENT_1_M2,
    SPEED_M_S,
    THESIS_NOISE_COEFFICIENT,
)
from .frames import rotation_body_to_ned

NoiseModel = Literal["thesis", "range_bearing"]
MotionModel = Literal["static", "constant_velocity"]

__all__ = [
    "ACCEPTED",
    "ANGLE_SLACK_RAD",
    "DockEstimator",
    "EstimateUpdate",
    "EstimatorSettings",
    "EstimatorStats",
    "GATE",
    "HELD",
    "NO_NAVIGATION",
    "NavigationHistory",
    "NavigationPose",
    "OUT_OF_ORDER",
    "PLAUSIBILITY",
    "REJECTION_CATEGORIES",
    "STALE",
    "THESIS_NOISE_COEFFICIENT",
    "UsblMeasurement",
    "fix_covariance",
    "fix_to_position",
    "line_of_sight_body",
    "position_to_fix",
    "range_bearing_covariance",
    "relative_sigma",
    "rotation_body_to_ned",
]

Array = NDArray[np.float64]

#: Slack on the bearing windows [-pi, pi] and [-pi/2, pi/2] (rad): float32 pi exceeds the
#: float64 one by 8.7e-8 rad.
ANGLE_SLACK_RAD = 1.0e-6

#: Categories of :attr:`EstimateUpdate.category`: the fix changed the estimate, was held for the
#: lock, or was rejected for one of :data:`REJECTION_CATEGORIES` (module docstring).
ACCEPTED = "accepted"
HELD = "held"
PLAUSIBILITY = "plausibility"
STALE = "stale"
OUT_OF_ORDER = "out-of-order"
NO_NAVIGATION = "no-navigation"
GATE = "gate"
REJECTION_CATEGORIES = (PLAUSIBILITY, STALE, OUT_OF_ORDER, NO_NAVIGATION, GATE)


# --------------------------------------------------------------------------------------------------
# Geometry
# --------------------------------------------------------------------------------------------------


def line_of_sight_body(azimuth_rad: float, elevation_rad: float) -> Array:
    """Unit line of sight d_b in {b} (FRD) of a bearing pair (module docstring), shape (3,)."""
    ce = math.cos(elevation_rad)
    return np.array(
        [ce * math.cos(azimuth_rad), ce * math.sin(azimuth_rad), math.sin(elevation_rad)]
    )


def fix_to_position(
    vehicle_position: Array,
    attitude: Array,
    slant_range_m: float,
    azimuth_rad: float,
    elevation_rad: float,
) -> Array:
    """Transponder position in {n}: p + rho R_b^n(attitude) d_b (module docstring).

    Parameters
    ----------
    vehicle_position : (3,) transceiver (vehicle origin) in {n} (m).
    attitude : (3,) roll, pitch, yaw (rad), zyx convention.
    slant_range_m, azimuth_rad, elevation_rad : the fix.

    Returns
    -------
    (3,) position in {n} (m).
    """
    rot = rotation_body_to_ned(*(float(a) for a in attitude))
    return np.asarray(vehicle_position, dtype=float) + slant_range_m * rot @ line_of_sight_body(
        azimuth_rad, elevation_rad
    )


def position_to_fix(
    vehicle_position: Array, attitude: Array, target: Array
) -> tuple[float, float, float]:
    """Forward model of :func:`fix_to_position`: (slant range (m), azimuth (rad, in (-pi, pi]),
    elevation (rad, in [-pi/2, pi/2])) of ``target`` (3,) in {n} seen from the vehicle."""
    rot = rotation_body_to_ned(*(float(a) for a in attitude))
    rel = rot.T @ (np.asarray(target, dtype=float) - np.asarray(vehicle_position, dtype=float))
    rho = float(np.linalg.norm(rel))
    if rho == 0.0:
        return 0.0, 0.0, 0.0
    return rho, math.atan2(rel[1], rel[0]), math.asin(max(-1.0, min(1.0, rel[2] / rho)))


def relative_sigma(range_m: float, coefficient: float = THESIS_NOISE_COEFFICIENT) -> float:
    """sigma(D_r) = coefficient * D_r^2 of (5-35): the 1-sigma *relative* DS position error."""
    return coefficient * range_m * range_m


def fix_covariance(
    position: Array,
    range_m: float,
    coefficient: float = THESIS_NOISE_COEFFICIENT,
    min_sigma_m: float = 0.0,
) -> Array:
    """Position covariance (3, 3) of a fix by (5-35): diag((p_i sigma(D_r))^2), each standard
    deviation floored at ``min_sigma_m`` (m)."""
    sigma = relative_sigma(range_m, coefficient)
    std = np.maximum(np.abs(np.asarray(position, dtype=float)) * sigma, min_sigma_m)
    return np.diag(std * std)


def range_bearing_covariance(
    attitude: Array,
    slant_range_m: float,
    azimuth_rad: float,
    elevation_rad: float,
    range_std_m: float,
    bearing_std_rad: float,
    min_sigma_m: float = 0.0,
) -> Array:
    """Position covariance (3, 3) in {n} of a fix with independent range and bearing errors
    (module docstring), each axis's variance raised to at least ``min_sigma_m``^2 (a diagonal
    PSD addition, so the result stays a covariance)."""
    ca, sa = math.cos(azimuth_rad), math.sin(azimuth_rad)
    ce, se = math.cos(elevation_rad), math.sin(elevation_rad)
    rho = slant_range_m
    jac_b = np.array(
        [
            [ce * ca, -rho * ce * sa, -rho * se * ca],
            [ce * sa, rho * ce * ca, -rho * se * sa],
            [se, 0.0, rho * ce],
        ]
    )
    jac = rotation_body_to_ned(*(float(a) for a in attitude)) @ jac_b
    cov: Array = jac @ np.diag([range_std_m**2, bearing_std_rad**2, bearing_std_rad**2]) @ jac.T
    cov = 0.5 * (cov + cov.T)
    floor: Array = np.diag(np.maximum(min_sigma_m**2 - np.diag(cov), 0.0))
    return cov + floor


# --------------------------------------------------------------------------------------------------
# Filter
# --------------------------------------------------------------------------------------------------


def chi2_quantile(probability: float, dof: int) -> float:
    """The chi-square quantile: what ``scipy.stats.chi2.ppf`` computes, to the bit, without
    importing scipy.stats (a second of a node's start-up)."""
    return float(2.0 * gammaincinv(0.5 * dof, probability))


@dataclass(frozen=True)
class UsblMeasurement:
    """One USBL fix: reception time (s), slant range (m), azimuth and elevation in {b} (rad), and
    the 1-sigma range (m) and bearing (rad) noise the transceiver reports with it (None: not
    reported; only checked for plausibility, the filter uses (5-35))."""

    stamp_s: float
    slant_range_m: float
    azimuth_rad: float
    elevation_rad: float
    range_noise_std_m: float | None = None
    bearing_noise_std_rad: float | None = None


@dataclass(frozen=True)
class NavigationPose:
    """The vehicle's navigation estimate at ``stamp_s`` (s): position (3,) in {n} (m) and
    attitude (3,) roll, pitch, yaw (rad)."""

    stamp_s: float
    position: Array
    attitude: Array


class NavigationHistory:
    """The vehicle's recent navigation poses, to place a fix at its ping time: a fix is stamped
    when the transceiver pinged and arrives after the acoustic travel time and processing, while
    the vehicle has moved and turned on. :meth:`at` interpolates between the two poses around a
    stamp, position linearly and attitude along the shortest rotation (scipy's
    :class:`~scipy.spatial.transform.Slerp`): at 20 Hz odometry the nearest pose alone can be
    25 ms off, 0.4 deg of bearing at a 0.3 rad/s turn, as large as a good USBL's noise.

    Parameters
    ----------
    span_s : poses older than this before the newest one are dropped (s).
    """

    def __init__(self, span_s: float) -> None:
        self.span_s = float(span_s)
        self._poses: deque[NavigationPose] = deque()

    def __len__(self) -> int:
        return len(self._poses)

    @property
    def latest(self) -> NavigationPose | None:
        return self._poses[-1] if self._poses else None

    def clear(self) -> None:
        self._poses.clear()

    def append(self, pose: NavigationPose) -> None:
        """Add the newest pose (stamps must increase; the caller resets on a clock jump)."""
        poses = self._poses
        if poses and pose.stamp_s <= poses[-1].stamp_s:
            raise ValueError(
                f"navigation stamp {pose.stamp_s:.6f} s not after {poses[-1].stamp_s:.6f} s"
            )
        poses.append(pose)
        while poses[0].stamp_s < pose.stamp_s - self.span_s:
            poses.popleft()

    def at(self, t: float) -> NavigationPose | None:
        """The pose at ``t`` (s): interpolated inside the history; outside it, the nearest end
        pose with its own stamp (the estimator then judges its lag); None when empty."""
        poses = self._poses
        if not poses:
            return None
        if t <= poses[0].stamp_s:
            return poses[0]
        if t >= poses[-1].stamp_s:
            return poses[-1]
        hi = bisect.bisect_left([p.stamp_s for p in poses], t)
        a, b = poses[hi - 1], poses[hi]
        w = (t - a.stamp_s) / (b.stamp_s - a.stamp_s)
        turn = Slerp([0.0, 1.0], Rotation.from_euler("ZYX", [a.attitude[::-1], b.attitude[::-1]]))
        attitude = turn([w]).as_euler("ZYX")[0][::-1]
        return NavigationPose(t, a.position + w * (b.position - a.position), attitude)


@dataclass(frozen=True)
class EstimatorSettings:
    """Settings of :class:`DockEstimator` (``config/nodes/dock_estimator.yaml``). SI units."""

    noise_model: NoiseModel = "thesis"
    noise_coefficient: float = field(
        default=THESIS_NOISE_COEFFICIENT, metadata=NOISE_COEFFICIENT_1_M2("positive")
    )
    range_sigma_fraction: float = field(default=0.001, metadata={"gt": 0.0, "max": 1.0})
    bearing_sigma_deg: float = field(default=0.5, metadata=ANGLE_DEG("positive", max=90.0))
    min_sigma_m: float = field(default=0.02, metadata=DISTANCE_M("positive"))
    process_noise_m2_s: float = field(default=0.0, metadata=DIFFUSION_M2_S())
    # the station's motion (module docstring): static (+ random walk) or constant velocity
    motion_model: MotionModel = "static"
    acceleration_noise_m2_s3: float = field(  # 100: a velocity walk of 10 m/s per sqrt(s)
        default=1.0e-4, metadata={"min": 0.0, "max": 100.0, "unit": "m^2/s^3"}
    )
    velocity_prior_sigma_m_s: float = field(default=1.0, metadata=SPEED_M_S("positive"))
    gate_probability: float = field(default=0.999, metadata={"gt": 0.0, "lt": 1.0})
    max_fix_age_s: float = field(default=5.0, metadata=DURATION_S("positive"))
    max_navigation_lag_s: float = field(default=1.0, metadata=DURATION_S("positive"))
    min_range_m: float = field(default=0.5, metadata=DISTANCE_M())
    max_range_m: float = field(default=2000.0, metadata=DISTANCE_M("positive"))
    prior_sigma_m: float = field(default=0.0, metadata=DISTANCE_M())
    # plausibility of every fix (module docstring)
    min_station_depth_m: float = field(default=0.0, metadata=DEPTH_M())
    max_station_depth_m: float = field(default=100.0, metadata=DEPTH_M("positive"))
    max_range_noise_std_m: float = field(default=100.0, metadata=DISTANCE_M("positive"))
    max_bearing_noise_std_deg: float = field(default=30.0, metadata=ANGLE_DEG("positive"))
    # the odometry kept to place fixes at their ping time (NavigationHistory)
    navigation_buffer_s: float = field(default=5.0, metadata=DURATION_S("positive", max=600.0))
    # lock and re-lock (module docstring); relock_after 0 = never, 1 is refused (no test)
    lock_fixes: int = field(default=1, metadata={"min": 1, "max": 100})
    relock_after: int = field(default=3, metadata={"min": 0, "max": 100})


@dataclass(frozen=True)
class EstimatorStats:
    """Counters of a :class:`DockEstimator` (a snapshot, e.g. for diagnostics). Every processed
    fix is in exactly one of ``accepted``, ``held`` and the ``rejected_*`` counters."""

    accepted: int = 0  # changed the estimate (first fix, lock and relock included)
    held: int = 0  # held for the lock before the first estimate
    relocks: int = 0  # re-initialisations on consistent gate-rejected fixes
    rejected_plausibility: int = 0
    rejected_stale: int = 0
    rejected_out_of_order: int = 0
    rejected_no_navigation: int = 0
    rejected_gate: int = 0

    @property
    def rejected(self) -> int:
        """All rejected fixes."""
        return (
            self.rejected_plausibility
            + self.rejected_stale
            + self.rejected_out_of_order
            + self.rejected_no_navigation
            + self.rejected_gate
        )

    @property
    def processed(self) -> int:
        """All fixes given to :meth:`DockEstimator.update`."""
        return self.accepted + self.held + self.rejected

    def as_dict(self) -> dict[str, int]:
        """The counters and the ``rejected`` and ``processed`` totals by name."""
        return {**asdict(self), "rejected": self.rejected, "processed": self.processed}


@dataclass(frozen=True)
class EstimateUpdate:
    """Outcome of :meth:`DockEstimator.update`.

    Attributes
    ----------
    accepted : the fix changed the estimate.
    reason : why it was accepted or rejected (one line).
    measured_position : (3,) the fix's DS position in {n} (NaN when it could not be formed).
    measurement_covariance : (3, 3) its (5-35) covariance (NaN when not formed).
    mahalanobis2 : squared Mahalanobis distance of the innovation (NaN when not gated).
    category : :data:`ACCEPTED`, :data:`HELD` (kept for the lock, no estimate yet) or one of
        :data:`REJECTION_CATEGORIES`.
    """

    accepted: bool
    reason: str
    measured_position: Array
    measurement_covariance: Array
    mahalanobis2: float
    category: str


class _Candidate(NamedTuple):
    """A plausible fix held for the lock or a relock: stamp (s), position (3,), covariance."""

    stamp_s: float
    position: Array
    covariance: Array


def _kalman_step(x: Array, p: Array, z: Array, r: Array) -> tuple[Array, Array, float]:
    """One update of the state x (n,) with a direct position measurement z (3,) of covariance r,
    H = [I3 0]: (x+, P+ in Joseph form, squared Mahalanobis distance of the innovation)."""
    innovation = z - x[:3]
    s_mat = p[:3, :3] + r
    d2 = float(innovation @ np.linalg.solve(s_mat, innovation))
    gain = np.linalg.solve(s_mat, p[:3]).T  # P H^T S^-1 (P, S symmetric), (n, 3)
    ikh = np.eye(x.shape[0])
    ikh[:, :3] -= gain  # I - K H
    return x + gain @ innovation, ikh @ p @ ikh.T + gain @ r @ gain.T, d2


class _Motion:
    """The motion model of ``settings.motion_model`` (module docstring), its matrices built once:
    the state dimension (3 static, 5 constant velocity), the start of a filter on a fix and the
    prediction over dt."""

    def __init__(self, settings: EstimatorSettings) -> None:
        self.moving = settings.motion_model == "constant_velocity"
        n = 5 if self.moving else 3
        self.dim = n
        self._walk = np.zeros((n, n))  # random walk q I3 on the position
        self._walk[:3, :3] = np.eye(3) * settings.process_noise_m2_s
        shift = np.zeros((n, n))  # A: d(p_n, p_e)/dt = (v_n, v_e); F(dt) = I + dt A (A^2 = 0)
        if self.moving:
            shift[0, 3] = shift[1, 4] = 1.0
        self._shift = shift
        a = settings.acceleration_noise_m2_s3  # Q = a (dt^3/3 A A^T + dt^2/2 (A + A^T) + dt A^T A)
        self._q3, self._q2, self._q1 = (
            a * shift @ shift.T,
            a * (shift + shift.T),
            a * shift.T @ shift,
        )
        self._velocity_prior = np.eye(2) * settings.velocity_prior_sigma_m_s**2

    def start(self, position: Array, covariance: Array) -> tuple[Array, Array]:
        """The state and covariance of a filter started on a position (a fix, the prior) of
        covariance (3, 3): velocity 0 +- ``velocity_prior_sigma_m_s`` (constant velocity)."""
        if not self.moving:
            return position, covariance
        x, p = np.zeros(5), np.zeros((5, 5))
        x[:3], p[:3, :3], p[3:, 3:] = position, covariance, self._velocity_prior
        return x, p

    def predict(self, x: Array, p: Array, dt: float) -> tuple[Array, Array]:
        """(x, P) predicted over ``dt`` >= 0 s: x <- F x, P <- F P F^T + Q(dt)."""
        walk = self._walk * dt
        if not self.moving:  # F = I: the random walk alone, as the static filter always did
            return x, p + walk
        f = np.eye(5) + dt * self._shift
        q = walk + dt**3 / 3.0 * self._q3 + dt**2 / 2.0 * self._q2 + dt * self._q1
        return f @ x, f @ p @ f.T + q


def _fuse(run: list[_Candidate], motion: _Motion) -> tuple[Array, Array, float, float]:
    """A fresh filter over ``run`` in stamp order: (state, covariance, last stamp, sum of the
    squared normalised innovations, chi-square with 3 (n - 1) DoF if they are consistent)."""
    ordered = sorted(run, key=lambda c: c.stamp_s)
    x, p = motion.start(ordered[0].position, ordered[0].covariance)
    t = ordered[0].stamp_s
    nis = 0.0
    for c in ordered[1:]:
        x, p = motion.predict(x, p, c.stamp_s - t)
        x, p, d2 = _kalman_step(x, p, c.position, c.covariance)
        nis += d2
        t = c.stamp_s
    return x, p, t, nis


class DockEstimator:
    """Kalman filter of the DS position from USBL fixes (module docstring).

    Parameters
    ----------
    settings : noise model, motion model, process noise, gate, rejection windows, lock and
        relock.
    prior_position : (3,) a prior DS position in {n} (m), e.g. the mission plan's; used with
        ``settings.prior_sigma_m`` (> 0) per axis. Without a prior (or with prior_sigma_m = 0) the
        lock on ``lock_fixes`` plausible fixes initialises the estimate.

    Raises
    ------
    ValueError
        An empty range or depth window, ``relock_after`` 1, or a non-finite prior.
    """

    def __init__(self, settings: EstimatorSettings, prior_position: Array | None = None) -> None:
        if settings.max_range_m <= settings.min_range_m:
            raise ValueError("max_range_m must exceed min_range_m")
        if settings.max_station_depth_m <= settings.min_station_depth_m:
            raise ValueError("max_station_depth_m must exceed min_station_depth_m")
        if settings.relock_after == 1:
            raise ValueError("relock_after must be 0 (never) or >= 2: one fix tests no consensus")
        self.settings = settings
        self._motion = _Motion(settings)
        self._gate = chi2_quantile(settings.gate_probability, 3)
        # threshold of a run of n candidates at index n - 1 (3 (n - 1) DoF; one fix always fits)
        self._consistency = [math.inf] + [
            chi2_quantile(settings.gate_probability, 3 * k)
            for k in range(1, max(settings.lock_fixes, settings.relock_after))
        ]
        self._x: Array | None = None  # state (3,) or (5,) (module docstring)
        self._p: Array | None = None
        self._t: float | None = None  # time of the estimate (last accepted fix)
        self._run: list[_Candidate] = []  # mutually consistent lock / relock candidates
        self._counts = dict.fromkeys((ACCEPTED, HELD, *REJECTION_CATEGORIES), 0)
        self._relocks = 0
        if prior_position is not None and settings.prior_sigma_m > 0.0:
            prior = np.asarray(prior_position, dtype=float).reshape(3)
            if not np.all(np.isfinite(prior)):
                raise ValueError(f"non-finite prior position {prior_position!r}")
            self._x, self._p = self._motion.start(
                prior.copy(), np.eye(3) * settings.prior_sigma_m**2
            )

    @property
    def gate(self) -> float:
        """Chi-square threshold on the squared Mahalanobis distance (3 DoF)."""
        return self._gate

    @property
    def stats(self) -> EstimatorStats:
        """Snapshot of the counters."""
        c = self._counts
        return EstimatorStats(
            accepted=c[ACCEPTED],
            held=c[HELD],
            relocks=self._relocks,
            rejected_plausibility=c[PLAUSIBILITY],
            rejected_stale=c[STALE],
            rejected_out_of_order=c[OUT_OF_ORDER],
            rejected_no_navigation=c[NO_NAVIGATION],
            rejected_gate=c[GATE],
        )

    @property
    def accepted(self) -> int:
        """Fixes that changed the estimate."""
        return self._counts[ACCEPTED]

    @property
    def rejected(self) -> int:
        """Fixes rejected for any reason (held lock candidates are not rejected)."""
        return sum(self._counts[k] for k in REJECTION_CATEGORIES)

    @property
    def candidates(self) -> int:
        """Length of the current run of mutually consistent lock / relock candidates."""
        return len(self._run)

    @property
    def position(self) -> Array | None:
        """(3,) DS position estimate in {n} at :attr:`stamp_s` (m), None before the first fix
        (and without a prior)."""
        return None if self._x is None else self._x[:3].copy()

    @property
    def covariance(self) -> Array | None:
        """(3, 3) covariance of :attr:`position` at :attr:`stamp_s` (m^2)."""
        return None if self._p is None else self._p[:3, :3].copy()

    @property
    def velocity(self) -> Array | None:
        """(3,) DS velocity estimate [v_n, v_e, 0] in {n} (m/s; the depth is constant), None for
        the static model and before the first estimate."""
        if self._x is None or not self._motion.moving:
            return None
        return np.array([self._x[3], self._x[4], 0.0])

    @property
    def velocity_covariance(self) -> Array | None:
        """(3, 3) covariance of :attr:`velocity` ((m/s)^2; zero vertical row and column), None
        like :attr:`velocity`."""
        if self._p is None or not self._motion.moving:
            return None
        cov = np.zeros((3, 3))
        cov[:2, :2] = self._p[3:, 3:]
        return cov

    @property
    def stamp_s(self) -> float | None:
        """Time of the last accepted fix (s), None before it."""
        return self._t

    def _predicted(self, t: float) -> tuple[Array, Array] | None:
        """The state and covariance predicted to ``t`` (s), never back before :attr:`stamp_s`."""
        if self._x is None or self._p is None:
            return None
        dt = max(0.0, t - self._t) if self._t is not None else 0.0
        return self._motion.predict(self._x, self._p, dt)

    def position_at(self, t: float) -> Array | None:
        """(3,) DS position predicted to time ``t`` (s) by the motion model (m): the estimate
        itself for the static model, and for any ``t`` not after :attr:`stamp_s`."""
        predicted = self._predicted(t)
        return None if predicted is None else predicted[0][:3].copy()

    def covariance_at(self, t: float) -> Array | None:
        """(3, 3) covariance of :meth:`position_at` ``t`` (m^2): propagated by the random walk
        (static) or, for the constant-velocity model, with the velocity's uncertainty and the
        acceleration noise too."""
        predicted = self._predicted(t)
        return None if predicted is None else predicted[1][:3, :3].copy()

    def fix_covariance(self, attitude: Array, fix: UsblMeasurement, position: Array) -> Array:
        """The covariance (3, 3) the filter gives ``fix``, whose DS position is ``position``:
        (5-35) or range + bearing by ``settings.noise_model`` (module docstring)."""
        s = self.settings
        if s.noise_model == "range_bearing":
            return range_bearing_covariance(
                attitude,
                fix.slant_range_m,
                fix.azimuth_rad,
                fix.elevation_rad,
                s.range_sigma_fraction * fix.slant_range_m,
                math.radians(s.bearing_sigma_deg),
                s.min_sigma_m,
            )
        return fix_covariance(position, fix.slant_range_m, s.noise_coefficient, s.min_sigma_m)

    def update(
        self, fix: UsblMeasurement, navigation: NavigationPose | None, now_s: float
    ) -> EstimateUpdate:
        """Process one fix with the navigation pose closest to its stamp, at time ``now_s`` (s).

        Returns
        -------
        EstimateUpdate
            ``accepted``, the reason and the category; a rejected or held fix leaves the
            estimate unchanged (module docstring: plausibility, lock and relock).
        """
        nan3, nan33 = np.full(3, math.nan), np.full((3, 3), math.nan)
        s = self.settings
        values = (fix.stamp_s, fix.slant_range_m, fix.azimuth_rad, fix.elevation_rad)
        if not all(math.isfinite(v) for v in values):
            return self._reject(
                PLAUSIBILITY,
                f"non-finite fix (stamp, range, azimuth, elevation) = {values}",
                nan3,
                nan33,
            )
        if not s.min_range_m <= fix.slant_range_m <= s.max_range_m:
            return self._reject(
                PLAUSIBILITY,
                f"range {fix.slant_range_m:.3f} m outside [{s.min_range_m:g}, {s.max_range_m:g}] m",
                nan3,
                nan33,
            )
        for name, angle, limit, window in (
            ("azimuth", fix.azimuth_rad, math.pi, "[-pi, pi]"),
            ("elevation", fix.elevation_rad, 0.5 * math.pi, "[-pi/2, pi/2]"),
        ):
            if abs(angle) > limit + ANGLE_SLACK_RAD:
                return self._reject(
                    PLAUSIBILITY,
                    f"{name} {angle:.6g} rad outside {window}: a "
                    "corrupt fix (bearings are not wrapped)",
                    nan3,
                    nan33,
                )
        for name, std, limit, unit in (
            ("range", fix.range_noise_std_m, s.max_range_noise_std_m, "m"),
            (
                "bearing",
                fix.bearing_noise_std_rad,
                math.radians(s.max_bearing_noise_std_deg),
                "rad",
            ),
        ):
            if std is not None and not 0.0 <= std <= limit:  # NaN fails too
                return self._reject(
                    PLAUSIBILITY,
                    f"reported {name} noise std {std:.6g} {unit} outside [0, {limit:.6g}] {unit}",
                    nan3,
                    nan33,
                )
        age = now_s - fix.stamp_s
        if age > s.max_fix_age_s:
            return self._reject(
                STALE, f"stale fix: {age:.3f} s old > {s.max_fix_age_s:g} s", nan3, nan33
            )
        if self._t is not None and fix.stamp_s <= self._t:
            return self._reject(
                OUT_OF_ORDER,
                f"out-of-order stamp: {fix.stamp_s:.3f} s is not "
                f"after the last accepted fix at {self._t:.3f} s",
                nan3,
                nan33,
            )
        if navigation is None:
            return self._reject(NO_NAVIGATION, "no navigation state yet", nan3, nan33)
        nav_values = (
            navigation.stamp_s,
            *np.ravel(navigation.position),
            *np.ravel(navigation.attitude),
        )
        if not all(math.isfinite(float(v)) for v in nav_values):
            return self._reject(NO_NAVIGATION, "non-finite navigation state", nan3, nan33)
        lag = abs(fix.stamp_s - navigation.stamp_s)
        if lag > s.max_navigation_lag_s:
            return self._reject(
                NO_NAVIGATION,
                "no navigation state at the fix time (nearest "
                f"{lag:.3f} s away > {s.max_navigation_lag_s:g} s)",
                nan3,
                nan33,
            )

        z = fix_to_position(
            navigation.position,
            navigation.attitude,
            fix.slant_range_m,
            fix.azimuth_rad,
            fix.elevation_rad,
        )
        r = self.fix_covariance(navigation.attitude, fix, z)
        if not s.min_station_depth_m <= z[2] <= s.max_station_depth_m:
            return self._reject(
                PLAUSIBILITY,
                f"station depth {z[2]:.2f} m outside "
                f"[{s.min_station_depth_m:g}, {s.max_station_depth_m:g}] m",
                z,
                r,
            )
        candidate = _Candidate(fix.stamp_s, z, r)
        if self._x is None or self._p is None:
            return self._lock(candidate)
        predicted = self._predicted(fix.stamp_s)
        assert predicted is not None
        x_new, p_new, d2 = _kalman_step(*predicted, z, r)
        if d2 > self._gate:
            return self._gate_reject(candidate, d2)
        self._run.clear()  # the gate took a fix: a relock run is no longer consecutive
        self._x, self._p, self._t = x_new, p_new, fix.stamp_s
        self._counts[ACCEPTED] += 1
        return EstimateUpdate(True, f"accepted (d^2 = {d2:.2f})", z, r, d2, ACCEPTED)

    def _extend_run(self, candidate: _Candidate) -> tuple[Array, Array, float, float]:
        """Append ``candidate`` to the run, dropping the oldest members until the run is mutually
        consistent; returns the run's fused (state, covariance, stamp, chi-square)."""
        self._run.append(candidate)
        while True:
            fused = _fuse(self._run, self._motion)
            if fused[3] <= self._consistency[len(self._run) - 1]:
                return fused
            del self._run[0]

    def _take_run(self, fused: tuple[Array, Array, float, float]) -> None:
        """Initialise the filter on the fused run and empty it."""
        self._x, self._p, self._t = fused[0], fused[1], fused[2]
        self._run.clear()
        self._counts[ACCEPTED] += 1

    def _consensus(self, n: int, chi_square: float) -> str:
        return f"chi-square {chi_square:.2f} <= {self._consistency[n - 1]:.2f}, {3 * (n - 1)} DoF"

    def _lock(self, candidate: _Candidate) -> EstimateUpdate:
        """No estimate yet: hold the fix, or initialise on ``lock_fixes`` consistent ones."""
        need = self.settings.lock_fixes
        fused = self._extend_run(candidate)
        n = len(self._run)
        z, r = candidate.position, candidate.covariance
        if n < need:
            self._counts[HELD] += 1
            return EstimateUpdate(
                False,
                f"held for the lock: {n} of {need} mutually consistent fixes",
                z,
                r,
                math.nan,
                HELD,
            )
        self._take_run(fused)
        reason = (
            "accepted (first fix)"
            if need == 1
            else f"accepted (locked on {n} mutually consistent fixes: "
            f"{self._consensus(n, fused[3])})"
        )
        return EstimateUpdate(True, reason, z, r, math.nan, ACCEPTED)

    def _gate_reject(self, candidate: _Candidate, d2: float) -> EstimateUpdate:
        """A fix beyond the gate: rejected, unless it completes a run of ``relock_after``
        mutually consistent ones, on which the filter re-initialises."""
        s = self.settings
        z, r = candidate.position, candidate.covariance
        why = (
            f"outlier: Mahalanobis d^2 = {d2:.2f} > {self._gate:.2f} "
            f"(chi-square 3 DoF, p = {s.gate_probability:g})"
        )
        if s.relock_after == 0:
            return self._reject(GATE, why, z, r, d2)
        fused = self._extend_run(candidate)
        n = len(self._run)
        if n < s.relock_after:
            return self._reject(
                GATE, f"{why}; {n} of {s.relock_after} mutually consistent for a relock", z, r, d2
            )
        self._take_run(fused)
        self._relocks += 1
        return EstimateUpdate(
            True,
            f"accepted: relock {self._relocks} on the last {n} fixes, "
            f"rejected by the gate (this one: d^2 = {d2:.2f} > "
            f"{self._gate:.2f}) but mutually consistent "
            f"({self._consensus(n, fused[3])})",
            z,
            r,
            d2,
            ACCEPTED,
        )

    def _reject(
        self, category: str, reason: str, z: Array, r: Array, d2: float = math.nan
    ) -> EstimateUpdate:
        self._counts[category] += 1
        return EstimateUpdate(False, reason, z, r, d2, category)
