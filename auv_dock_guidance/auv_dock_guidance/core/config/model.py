"""The guidance vehicle model, the docking station and the scenario: their public parameter types
and the loaders of their files (docs/design.md §2, §3, §5 and §6).

:func:`load_vehicle`, :func:`load_station` and :func:`load_scenario` validate their YAML files with
:func:`.validation.from_mapping` into the public types (SI units, radians; degrees only appear in
YAML keys ending in ``_deg`` / ``_deg_s``). Where a file's layout differs from its type (nested
sections, other key names, degrees), a small private schema (``_XxxYaml``) describes the file.

The parameter sets implement the reduced 4-DoF model (3-18)-(3-21), the funnel docking station and
its docking-enabling conditions (3-52), and the docking problem's boundary data (3-22)-(3-25),
constraints (3-42)/(3-43) and costs (3-35)/(3-36).
"""

from __future__ import annotations

import math
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from .files import _is_path_like, _resolve, read_yaml
from .online import OnlineScenario, load_online
from .validation import (
    ANGLE_DEG,
    BODY_M,
    DEPTH_M,
    DISTANCE_M,
    DRAG,
    DURATION_S,
    INERTIA_KG_M2,
    MASS_KG,
    MOMENT_NM,
    MOMENT_RATE_NM_S,
    POSITION_M,
    RATE_DEG_S,
    SPEED_M_S,
    THRUST_N,
    THRUST_RATE_N_S,
    WEIGHT,
    ConfigError,
    _describe,
    format_number,
    from_mapping,
)

__all__ = [
    "Actuators",
    "DockPose",
    "Limits",
    "NoFlyZone",
    "Objective",
    "Scenario",
    "StartState",
    "StationParams",
    "VehicleParams",
    "load_scenario",
    "load_station",
    "load_vehicle",
]


# --------------------------------------------------------------------------------------------------
# Public parameter types
# --------------------------------------------------------------------------------------------------


def _wrap_angle(angle: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


@dataclass(frozen=True)
class Actuators:
    """What the guidance knows of a vehicle's thrusters: its file's ``actuators:`` section.

    The generalised thrust limits [Tu, Tw, Tr] the controller saturates at (docs/design.md §10) and
    the thrusters' first-order time constant (the controller's feed-forward lead with
    ``lead_from_vehicle``). The simulator's thrusters (the ``sim:`` section) must imply exactly
    these (``auv_dock_sim.core.sim_params.load_sim_vehicle`` checks it), so there is one truth.

    Attributes
    ----------
    max_surge_thrust_n, max_heave_thrust_n : float
        Largest |Tu|, |Tw| the thrusters deliver (N).
    max_yaw_moment_nm : float
        Largest |Tr| (N m).
    thruster_time_constant_s : float
        First-order lag of every thruster (s).
    """

    max_surge_thrust_n: float = field(metadata=THRUST_N("positive"))
    max_heave_thrust_n: float = field(metadata=THRUST_N("positive"))
    max_yaw_moment_nm: float = field(metadata=MOMENT_NM("positive"))
    thruster_time_constant_s: float = field(metadata=DURATION_S("positive", max=10.0))

    @property
    def thrust_limits(self) -> NDArray[np.float64]:
        """[Tu, Tw, Tr] limits (N, N, N m), shape (3,), as the controller takes them."""
        return np.array([self.max_surge_thrust_n, self.max_heave_thrust_n, self.max_yaw_moment_nm])


@dataclass(frozen=True)
class VehicleParams:
    """Reduced 4-DoF planning model (3-18)-(3-21), docs/design.md §3, and its actuators.

    Inertias are effective (rigid body plus added mass); drag coefficients are negative.

    Attributes
    ----------
    name : str
    mass_surge_kg : float
        m_u = m - X_udot (kg).
    mass_heave_kg : float
        m_w = m - Z_wdot (kg).
    inertia_yaw_kg_m2 : float
        I_r = I_z - N_rdot (kg m^2).
    x_u, x_uu : float
        Surge drag X_u (kg/s) and X_u|u| (kg/m).
    z_w, z_ww : float
        Heave drag Z_w (kg/s) and Z_w|w| (kg/m).
    n_r, n_rr : float
        Yaw drag N_r (kg m^2/s) and N_r|r| (kg m^2).
    actuators : Actuators
        Generalised thrust limits and thruster time constant.
    source : Path or None
        File the parameters were loaded from.
    """

    name: str
    mass_surge_kg: float
    mass_heave_kg: float
    inertia_yaw_kg_m2: float
    x_u: float
    x_uu: float
    z_w: float
    z_ww: float
    n_r: float
    n_rr: float
    actuators: Actuators
    source: Path | None = None

    def max_surge_m_s(self, surge_thrust_n: float) -> float:
        """The surge speed a thrust of ``surge_thrust_n`` holds against drag (3-19):
        (X_u + X_u|u| u) u + T = 0 for u > 0."""
        a, b = -self.x_uu, -self.x_u  # the drag is a u^2 + b u with a, b >= 0
        if a == 0.0:
            return surge_thrust_n / b if b > 0.0 else math.inf
        return (-b + math.sqrt(b * b + 4.0 * a * surge_thrust_n)) / (2.0 * a)


@dataclass(frozen=True)
class StationParams:
    """Funnel docking station (docs/design.md §5, thesis Fig. 3.2) and its tolerances (3-52).

    Attributes
    ----------
    name : str
    mouth_radius_m : float
        R_d (m).
    throat_radius_m : float
        r_d (m), smaller than R_d.
    sector_length_m : float
        h_d (m).
    entrance_angle_rad : float
        alpha_d (rad), in (0, 2 pi].
    heading_tolerance_fraction : float
        Fraction of alpha_d allowed as heading error (0.15 in (3-52)).
    surge_tolerance_m_s, heave_tolerance_m_s : float
        eps_u, eps_w (m/s).
    yaw_rate_tolerance_rad_s : float
        eps_r (rad/s).
    source : Path or None
        File the parameters were loaded from.
    """

    name: str
    mouth_radius_m: float
    throat_radius_m: float
    sector_length_m: float
    entrance_angle_rad: float
    heading_tolerance_fraction: float
    surge_tolerance_m_s: float
    heave_tolerance_m_s: float
    yaw_rate_tolerance_rad_s: float
    source: Path | None = None

    @property
    def position_tolerance_m(self) -> float:
        """Arrival position tolerance h_d (m), (3-52)."""
        return self.sector_length_m

    @property
    def heading_tolerance_rad(self) -> float:
        """Arrival heading tolerance 0.15 alpha_d (rad), (3-52)."""
        return self.heading_tolerance_fraction * self.entrance_angle_rad


@dataclass(frozen=True)
class NoFlyZone:
    """Spherical no-fly zone (3-43): centre in {n} (NED, m) and radius (m)."""

    north_m: float = field(metadata=POSITION_M())
    east_m: float = field(metadata=POSITION_M())
    depth_m: float = field(metadata=DEPTH_M())
    radius_m: float = field(metadata=DISTANCE_M("positive"))

    @property
    def center(self) -> NDArray[np.float64]:
        """Centre [x, y, z] (m), shape (3,)."""
        return np.array([self.north_m, self.east_m, self.depth_m], dtype=np.float64)


@dataclass(frozen=True)
class StartState:
    """Initial state X(t0) of the 7-state model (3-22): position NED (m), heading (rad), velocities."""

    north_m: float
    east_m: float
    depth_m: float
    heading_rad: float
    surge_m_s: float
    heave_m_s: float
    yaw_rate_rad_s: float

    @property
    def as_array(self) -> NDArray[np.float64]:
        """State [x, y, z, psi, u, w, r] in the thesis's order, shape (7,)."""
        return np.array(
            [
                self.north_m,
                self.east_m,
                self.depth_m,
                self.heading_rad,
                self.surge_m_s,
                self.heave_m_s,
                self.yaw_rate_rad_s,
            ],
            dtype=np.float64,
        )

    @property
    def position(self) -> NDArray[np.float64]:
        """Position [x, y, z] (m), shape (3,)."""
        return np.array([self.north_m, self.east_m, self.depth_m], dtype=np.float64)


@dataclass(frozen=True)
class DockPose:
    """Docking-station pose: position NED (m) and heading psi_d (rad), the direction the mouth faces;
    for a moving station (towed, docs/design.md §17) its constant velocity in {n} (m/s), the position
    being the one at t = 0. ``velocity`` None: a station at rest."""

    north_m: float
    east_m: float
    depth_m: float
    heading_rad: float
    velocity_ne_m_s: tuple[float, float] | None = None

    @property
    def velocity(self) -> NDArray[np.float64] | None:
        """[v_n, v_e, 0] (m/s), or None for a station at rest (no velocity, or a zero one:
        planned as the thesis's station, the same plans)."""
        if self.velocity_ne_m_s is None or not any(self.velocity_ne_m_s):
            return None
        return np.array([*self.velocity_ne_m_s, 0.0])

    @property
    def arrival_heading_rad(self) -> float:
        """Heading the vehicle must arrive with, psi_f = psi_d - pi wrapped to (-pi, pi] (rad)."""
        return _wrap_angle(self.heading_rad - math.pi)

    @property
    def position(self) -> NDArray[np.float64]:
        """Position [x, y, z] (m), shape (3,)."""
        return np.array([self.north_m, self.east_m, self.depth_m], dtype=np.float64)


@dataclass(frozen=True)
class Objective:
    """Cost weights: J = energy_weight * J_energy (3-35)/(4-9) + time_weight * t_f (3-36)."""

    energy_weight: float
    time_weight: float

    @property
    def kind(self) -> Literal["energy", "time", "mixed"]:
        """``"energy"`` (time weight 0), ``"time"`` (energy weight 0) or ``"mixed"``."""
        if self.time_weight == 0.0:
            return "energy"
        if self.energy_weight == 0.0:
            return "time"
        return "mixed"


@dataclass(frozen=True)
class Limits:
    """Actuator and path bounds (3-42), (4-17): thrust (N), moment (N m), yaw rate (rad/s), rates."""

    surge_thrust_n: float
    heave_thrust_n: float
    yaw_moment_nm: float
    yaw_rate_rad_s: float
    thrust_rate_n_s: float
    yaw_moment_rate_nm_s: float


@dataclass(frozen=True)
class Scenario:
    """One docking problem (3-22)-(3-25) with the vehicle and station it uses.

    Attributes
    ----------
    name, description : str
    vehicle : VehicleParams
    station : StationParams
    formulation : {"7-state", "10-state"}
        Controls as inputs (3-18)-(3-21) or as states with bounded rates (4-16)/(4-17).
    current_north_m_s, current_east_m_s : float
        Constant current (cx, cy) in {n} (m/s).
    start : StartState
    dock : DockPose
    arrival_surge_m_s : float or None
        u_f; None when free.
    arrival_time_s : float or None
        t_f; None when free.
    objective : Objective
    limits : Limits
    no_fly_zones : tuple of NoFlyZone
    source : Path or None
        File the scenario was loaded from.
    online : OnlineScenario or None
        The ``online:`` section (sensing and guidance overrides); None: an offline scenario.
    """

    name: str
    description: str
    vehicle: VehicleParams
    station: StationParams
    formulation: Literal["7-state", "10-state"]
    current_north_m_s: float
    current_east_m_s: float
    start: StartState
    dock: DockPose
    arrival_surge_m_s: float | None
    arrival_time_s: float | None
    objective: Objective
    limits: Limits
    no_fly_zones: tuple[NoFlyZone, ...]
    source: Path | None = None
    online: OnlineScenario | None = None


# --------------------------------------------------------------------------------------------------
# YAML schemas (validated by from_mapping, then converted to the public types)
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _ReducedModelYaml:
    mass_surge_kg: float = field(metadata=MASS_KG("positive"))
    mass_heave_kg: float = field(metadata=MASS_KG("positive"))
    inertia_yaw_kg_m2: float = field(metadata=INERTIA_KG_M2("positive"))
    drag_surge_linear_kg_s: float = field(metadata=DRAG)
    drag_surge_quadratic_kg_m: float = field(metadata=DRAG)
    drag_heave_linear_kg_s: float = field(metadata=DRAG)
    drag_heave_quadratic_kg_m: float = field(metadata=DRAG)
    drag_yaw_linear_kg_m2_s: float = field(metadata=DRAG)
    drag_yaw_quadratic_kg_m2: float = field(metadata=DRAG)


@dataclass(frozen=True)
class _VehicleYaml:
    name: str
    reduced_model: _ReducedModelYaml
    actuators: Actuators
    description: str = ""
    sim: Any = None  # 6-DoF simulation section, read by the simulator (ignored here)


@dataclass(frozen=True)
class _GeometryYaml:
    mouth_radius_m: float = field(metadata=BODY_M("positive"))
    throat_radius_m: float = field(metadata=BODY_M("positive"))
    sector_length_m: float = field(metadata=BODY_M("positive"))
    entrance_angle_deg: float = field(metadata=ANGLE_DEG("positive"))


@dataclass(frozen=True)
class _EnablingYaml:
    heading_fraction_of_entrance_angle: float = field(metadata={"gt": 0.0, "max": 1.0})
    surge_m_s: float = field(metadata=SPEED_M_S("positive"))
    heave_m_s: float = field(metadata=SPEED_M_S("positive"))
    yaw_rate_deg_s: float = field(metadata=RATE_DEG_S("positive"))


@dataclass(frozen=True)
class _StationYaml:
    name: str
    geometry: _GeometryYaml
    docking_enabling: _EnablingYaml
    description: str = ""


@dataclass(frozen=True)
class _CurrentYaml:
    north: float = field(metadata=SPEED_M_S())
    east: float = field(metadata=SPEED_M_S())


@dataclass(frozen=True)
class _StartYaml:
    north_m: float = field(metadata=POSITION_M())
    east_m: float = field(metadata=POSITION_M())
    depth_m: float = field(metadata=DEPTH_M())
    heading_deg: float = field(metadata=ANGLE_DEG())
    surge_m_s: float = field(metadata=SPEED_M_S())
    heave_m_s: float = field(metadata=SPEED_M_S())
    yaw_rate_deg_s: float = field(metadata=RATE_DEG_S())


@dataclass(frozen=True)
class _DockYaml:
    north_m: float = field(metadata=POSITION_M())
    east_m: float = field(metadata=POSITION_M())
    depth_m: float = field(metadata=DEPTH_M())
    heading_deg: float = field(metadata=ANGLE_DEG())
    velocity_m_s: _CurrentYaml | None = None  # {north, east}: a moving (towed) station


@dataclass(frozen=True)
class _ArrivalYaml:
    surge_m_s: float | None = field(metadata=SPEED_M_S("positive", none_word="free"))
    time_s: float | None = field(metadata=DURATION_S("positive", none_word="free"))


@dataclass(frozen=True)
class _ObjectiveYaml:
    energy: float = field(default=0.0, metadata=WEIGHT())
    time: float = field(default=0.0, metadata=WEIGHT())


@dataclass(frozen=True)
class _LimitsYaml:
    surge_thrust_n: float = field(metadata=THRUST_N("positive"))
    heave_thrust_n: float = field(metadata=THRUST_N("positive"))
    yaw_moment_nm: float = field(metadata=MOMENT_NM("positive"))
    yaw_rate_deg_s: float = field(metadata=RATE_DEG_S("positive"))
    thrust_rate_n_s: float = field(metadata=THRUST_RATE_N_S())
    yaw_moment_rate_nm_s: float = field(metadata=MOMENT_RATE_NM_S())


@dataclass(frozen=True)
class _ScenarioYaml:
    name: str
    vehicle: str
    station: str
    formulation: Literal["7-state", "10-state"]
    current_m_s: _CurrentYaml
    start: _StartYaml
    dock: _DockYaml
    arrival: _ArrivalYaml
    objective: Any  # energy | time | {energy: w, time: w}: see _objective()
    limits: _LimitsYaml
    description: str = ""
    no_fly_zones: Any = None  # list of NoFlyZone mappings: see _no_fly_zones()
    online: Any = None  # the sensing of an online scenario: see online.load_online()


# --------------------------------------------------------------------------------------------------
# Loaders
# --------------------------------------------------------------------------------------------------


def load_vehicle(name_or_path: str | Path, config_dir: Path | None = None) -> VehicleParams:
    """Load the reduced-model parameters (3-18)-(3-21) and the actuators of a vehicle.

    Top-level keys: ``name``, ``description`` (optional), ``reduced_model`` (masses, inertia and the
    six drag coefficients; masses > 0, drags <= 0) and ``actuators`` (:class:`Actuators`: the
    generalised thrust limits and the thruster time constant, > 0). A top-level ``sim`` section
    (the 6-DoF simulation model, read by the simulator) may be present and is ignored here; any
    other key is an error.

    Parameters
    ----------
    name_or_path : str or Path
        A name (``"flinders_auv"`` -> ``<config_dir>/vehicles/flinders_auv.yaml``) or a path (anything
        with a suffix or a path separator; relative to the working directory).
    config_dir : Path, optional
        Configuration directory; :func:`default_config_dir` if None.

    Returns
    -------
    VehicleParams

    Raises
    ------
    ConfigError
        Missing file, YAML syntax error or invalid values.
    """
    path = _resolve(name_or_path, "vehicles", config_dir)
    raw = from_mapping(_VehicleYaml, read_yaml(path), path, "")
    m = raw.reduced_model
    return VehicleParams(
        name=raw.name,
        mass_surge_kg=m.mass_surge_kg,
        mass_heave_kg=m.mass_heave_kg,
        inertia_yaw_kg_m2=m.inertia_yaw_kg_m2,
        x_u=m.drag_surge_linear_kg_s,
        x_uu=m.drag_surge_quadratic_kg_m,
        z_w=m.drag_heave_linear_kg_s,
        z_ww=m.drag_heave_quadratic_kg_m,
        n_r=m.drag_yaw_linear_kg_m2_s,
        n_rr=m.drag_yaw_quadratic_kg_m2,
        actuators=raw.actuators,
        source=path,
    )


def load_station(name_or_path: str | Path, config_dir: Path | None = None) -> StationParams:
    """Load a funnel docking station and its docking-enabling tolerances (3-52).

    Top-level keys: ``name``, ``description`` (optional), ``geometry`` (``mouth_radius_m``,
    ``throat_radius_m`` < mouth radius, ``sector_length_m``, ``entrance_angle_deg`` in (0, 360]) and
    ``docking_enabling`` (``heading_fraction_of_entrance_angle`` in (0, 1], ``surge_m_s``,
    ``heave_m_s``, ``yaw_rate_deg_s``; all > 0).

    Parameters
    ----------
    name_or_path : str or Path
        A name (``<config_dir>/stations/<name>.yaml``) or a path.
    config_dir : Path, optional
        Configuration directory; :func:`default_config_dir` if None.

    Returns
    -------
    StationParams

    Raises
    ------
    ConfigError
        Missing file, YAML syntax error or invalid values.
    """
    path = _resolve(name_or_path, "stations", config_dir)
    raw = from_mapping(_StationYaml, read_yaml(path), path, "")
    g, e = raw.geometry, raw.docking_enabling
    if g.throat_radius_m >= g.mouth_radius_m:
        raise ConfigError(
            path,
            "geometry.throat_radius_m",
            f"must be smaller than mouth_radius_m ({format_number(g.mouth_radius_m)} m), "
            f"got {format_number(g.throat_radius_m)}",
        )
    return StationParams(
        name=raw.name,
        mouth_radius_m=g.mouth_radius_m,
        throat_radius_m=g.throat_radius_m,
        sector_length_m=g.sector_length_m,
        entrance_angle_rad=math.radians(g.entrance_angle_deg),
        heading_tolerance_fraction=e.heading_fraction_of_entrance_angle,
        surge_tolerance_m_s=e.surge_m_s,
        heave_tolerance_m_s=e.heave_m_s,
        yaw_rate_tolerance_rad_s=math.radians(e.yaw_rate_deg_s),
        source=path,
    )


def _objective(value: object, path: Path) -> Objective:
    words = {"energy": Objective(1.0, 0.0), "time": Objective(0.0, 1.0)}
    if isinstance(value, str):
        if value not in words:
            raise ConfigError(
                path,
                "objective",
                f"expected energy, time or a mapping {{energy: <weight>, time: <weight>}}; "
                f"got {_describe(value)}",
            )
        return words[value]
    if isinstance(value, Mapping):
        raw = from_mapping(_ObjectiveYaml, value, path, "objective")
        if raw.energy == 0.0 and raw.time == 0.0:
            raise ConfigError(
                path, "objective", "at least one of the weights energy, time must be > 0"
            )
        return Objective(energy_weight=raw.energy, time_weight=raw.time)
    raise ConfigError(
        path,
        "objective",
        f"expected energy, time or a mapping {{energy: <weight>, time: <weight>}}; got {_describe(value)}",
    )


def _no_fly_zones(value: object, path: Path) -> tuple[NoFlyZone, ...]:
    if value is None:
        return ()
    if not isinstance(value, list):
        raise ConfigError(
            path, "no_fly_zones", f"expected a list of mappings, got {_describe(value)}"
        )
    return tuple(
        from_mapping(NoFlyZone, item, path, f"no_fly_zones[{i}]") for i, item in enumerate(value)
    )


def _check_outside(
    zones: tuple[NoFlyZone, ...], point: NDArray[np.float64], what: str, path: Path
) -> None:
    for i, zone in enumerate(zones):
        distance = float(np.linalg.norm(point - zone.center))
        if distance <= zone.radius_m:
            relation = "<" if distance < zone.radius_m else "="
            raise ConfigError(
                path,
                f"no_fly_zones[{i}]",
                f"the {what} position lies inside this no-fly zone "
                f"(distance {format_number(distance)} m {relation} radius "
                f"{format_number(zone.radius_m)} m)",
            )


def load_scenario(name_or_path: str | Path, config_dir: Path | None = None) -> Scenario:
    """Load a docking scenario (docs/design.md §7) with its vehicle and station.

    Schema (see ``config/scenarios/s1.yaml``): ``name``, ``description``, ``vehicle`` and ``station``
    (names in ``<config_dir>/vehicles|stations/``, or paths relative to the scenario file),
    ``formulation`` (``7-state`` | ``10-state``), ``current_m_s: {north, east}``, ``start`` (position,
    ``heading_deg``, ``surge_m_s``, ``heave_m_s``, ``yaw_rate_deg_s``), ``dock`` (position and
    ``heading_deg``, the direction the funnel mouth faces), ``arrival: {surge_m_s, time_s}`` (each a
    positive number or the word ``free``), ``objective`` (``energy`` | ``time`` |
    ``{energy: w, time: w}``), ``limits`` (all > 0) and optionally ``no_fly_zones`` (list of
    ``{north_m, east_m, depth_m, radius_m}``). Depths are >= 0; neither the start nor the dock
    position may lie inside (or on) a no-fly zone.

    Parameters
    ----------
    name_or_path : str or Path
        A name, case-insensitive (``"s1"`` or ``"S1"`` -> ``<config_dir>/scenarios/s1.yaml``), or a path
        (anything with a suffix or a path separator; relative to the working directory).
    config_dir : Path, optional
        Configuration directory used for the scenario name and the vehicle/station names;
        :func:`default_config_dir` if None (also for a scenario given by path).

    Returns
    -------
    Scenario
        Angles in radians, speeds in m/s; free arrival values are None.

    Raises
    ------
    ConfigError
        Missing file, YAML syntax error, invalid values, or a vehicle/station that cannot be loaded
        (a missing one is reported against the scenario's ``vehicle``/``station`` key).
    """
    path = _resolve(name_or_path, "scenarios", config_dir)
    raw = from_mapping(_ScenarioYaml, read_yaml(path), path, "")
    objective = _objective(raw.objective, path)
    zones = _no_fly_zones(raw.no_fly_zones, path)

    start = StartState(
        north_m=raw.start.north_m,
        east_m=raw.start.east_m,
        depth_m=raw.start.depth_m,
        heading_rad=math.radians(raw.start.heading_deg),
        surge_m_s=raw.start.surge_m_s,
        heave_m_s=raw.start.heave_m_s,
        yaw_rate_rad_s=math.radians(raw.start.yaw_rate_deg_s),
    )
    moving = raw.dock.velocity_m_s
    dock = DockPose(
        north_m=raw.dock.north_m,
        east_m=raw.dock.east_m,
        depth_m=raw.dock.depth_m,
        heading_rad=math.radians(raw.dock.heading_deg),
        velocity_ne_m_s=(moving.north, moving.east) if moving is not None else None,
    )
    _check_outside(zones, start.position, "start", path)
    _check_outside(zones, dock.position, "dock", path)

    vehicle = _load_referenced(load_vehicle, raw.vehicle, "vehicle", path, config_dir)
    station = _load_referenced(load_station, raw.station, "station", path, config_dir)
    lim = raw.limits
    if moving is not None:
        _check_station_speed(math.hypot(moving.north, moving.east), vehicle, lim, path)
    return Scenario(
        name=raw.name,
        description=raw.description,
        vehicle=vehicle,
        station=station,
        formulation=raw.formulation,
        current_north_m_s=raw.current_m_s.north,
        current_east_m_s=raw.current_m_s.east,
        start=start,
        dock=dock,
        arrival_surge_m_s=raw.arrival.surge_m_s,
        arrival_time_s=raw.arrival.time_s,
        objective=objective,
        limits=Limits(
            surge_thrust_n=lim.surge_thrust_n,
            heave_thrust_n=lim.heave_thrust_n,
            yaw_moment_nm=lim.yaw_moment_nm,
            yaw_rate_rad_s=math.radians(lim.yaw_rate_deg_s),
            thrust_rate_n_s=lim.thrust_rate_n_s,
            yaw_moment_rate_nm_s=lim.yaw_moment_rate_nm_s,
        ),
        no_fly_zones=zones,
        source=path,
        online=load_online(raw.online, path),
    )


def _check_station_speed(
    speed: float, vehicle: VehicleParams, limits: _LimitsYaml, path: Path
) -> None:
    """A moving station must be slower than the surge speed the thrust bound can hold."""
    fastest = vehicle.max_surge_m_s(limits.surge_thrust_n)
    if speed >= fastest:
        raise ConfigError(
            path,
            "dock.velocity_m_s",
            f"the station's speed {format_number(speed)} m/s cannot be beaten: the surge bound "
            f"{format_number(limits.surge_thrust_n)} N holds {format_number(fastest)} m/s at most "
            "against drag",
        )


def _load_referenced[T](
    loader: typing.Callable[[str | Path, Path | None], T],
    ref: str,
    key: str,
    scenario_path: Path,
    config_dir: Path | None,
) -> T:
    """Load the vehicle/station a scenario names; a missing file is reported against the scenario."""
    kind = f"{key}s"
    if _is_path_like(ref):
        target = _resolve(ref, kind, config_dir, relative_to=scenario_path.parent)
        if not target.is_file():
            raise ConfigError(scenario_path, key, f"file not found: {target}")
        return loader(target, config_dir)
    try:
        target = _resolve(ref, kind, config_dir)
    except ConfigError as err:
        raise ConfigError(scenario_path, key, err.detail) from None
    return loader(target, config_dir)
