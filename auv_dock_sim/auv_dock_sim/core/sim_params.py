"""The 6-DoF simulation model (3-1)-(3-17) of a vehicle: the schema of its file's ``sim:`` section,
:class:`SimVehicleParams` and its loader :func:`load_sim_vehicle` (docs/design.md §3, §4).

The section is validated by the guidance configuration's validator
(:func:`auv_dock_guidance.core.config.from_mapping`), so its errors name file and key like every
other configuration error. The 6-DoF model must reduce to the guidance vehicle model: its effective
inertias equal the reduced model's (3-18)-(3-21), and the generalised thrust limits and the thruster
time constant its thrusters imply equal the vehicle's ``actuators:`` section, which is what the
guidance (the controller's saturation and feed-forward lead) knows of the thrusters.
"""

from __future__ import annotations

import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auv_dock_guidance.core.config import (
    BODY_M,
    COUPLING,
    DRAG,
    DURATION_S,
    GRAVITY_M_S2,
    HYDRODYNAMIC,
    INERTIA_KG_M2,
    MASS_KG,
    THRUST_N,
    ConfigError,
    VehicleParams,
    format_number,
    from_mapping,
    load_vehicle,
    read_yaml,
)

__all__ = ["SimVehicleParams", "load_sim_vehicle"]


@dataclass(frozen=True)
class _SimRigidBodyYaml:
    mass_kg: float = field(metadata=MASS_KG("positive"))
    inertia_xx_kg_m2: float = field(metadata=INERTIA_KG_M2("positive"))
    inertia_yy_kg_m2: float = field(metadata=INERTIA_KG_M2("positive"))
    inertia_zz_kg_m2: float = field(metadata=INERTIA_KG_M2("positive"))
    gravity_m_s2: float = field(metadata=GRAVITY_M_S2())
    net_buoyancy_n: float = field(metadata=THRUST_N())
    metacentric_height_m: float = field(metadata=BODY_M("positive"))
    nose_x_m: float = field(metadata=BODY_M("positive"))


@dataclass(frozen=True)
class _SimAddedMassYaml:
    x_udot_kg: float = field(metadata=DRAG)
    y_vdot_kg: float = field(metadata=DRAG)
    z_wdot_kg: float = field(metadata=DRAG)
    k_pdot_kg_m2: float = field(metadata=DRAG)
    m_qdot_kg_m2: float = field(metadata=DRAG)
    n_rdot_kg_m2: float = field(metadata=DRAG)
    y_rdot_kg_m: float = field(metadata=COUPLING)
    z_qdot_kg_m: float = field(metadata=COUPLING)
    m_wdot_kg_m: float = field(metadata=COUPLING)
    n_vdot_kg_m: float = field(metadata=COUPLING)


@dataclass(frozen=True)
class _SimDampingYaml:
    sway_linear_kg_s: float = field(metadata=DRAG)
    sway_quadratic_kg_m: float = field(metadata=DRAG)
    roll_linear_kg_m2_s: float = field(metadata=DRAG)
    roll_quadratic_kg_m2: float = field(metadata=DRAG)
    pitch_linear_kg_m2_s: float = field(metadata=DRAG)
    pitch_quadratic_kg_m2: float = field(metadata=DRAG)


@dataclass(frozen=True)
class _SimLiftYaml:
    y_uv_kg_m: float = field(metadata=COUPLING)
    z_uw_kg_m: float = field(metadata=COUPLING)
    m_uw_kg: float = field(metadata=COUPLING)
    n_uv_kg: float = field(metadata=COUPLING)
    y_ur_kg: float = field(metadata=COUPLING)
    z_uq_kg: float = field(metadata=COUPLING)
    m_uq_kg_m: float = field(metadata=COUPLING)
    n_ur_kg_m: float = field(metadata=COUPLING)
    y_rr_kg_m: float = field(metadata=COUPLING)
    z_qq_kg_m: float = field(metadata=COUPLING)
    m_ww_kg: float = field(metadata=COUPLING)
    n_vv_kg: float = field(metadata=COUPLING)


@dataclass(frozen=True)
class _SimPairYaml:
    fore_x_m: float = field(metadata=BODY_M("positive"))
    aft_x_m: float = field(metadata=BODY_M("negative"))
    max_thrust_n: float = field(metadata=THRUST_N("positive"))


@dataclass(frozen=True)
class _SimPitchHoldYaml:
    stiffness_nm_rad: float = field(metadata=HYDRODYNAMIC("nonneg", unit="N m/rad"))
    damping_nm_s_rad: float = field(metadata=HYDRODYNAMIC("nonneg", unit="N m s/rad"))


@dataclass(frozen=True)
class _SimThrustersYaml:
    time_constant_s: float = field(metadata=DURATION_S("positive", max=10.0))
    main_max_thrust_n: float = field(metadata=THRUST_N("positive"))
    lateral: _SimPairYaml
    vertical: _SimPairYaml
    pitch_hold: _SimPitchHoldYaml


@dataclass(frozen=True)
class _SimYaml:
    rigid_body: _SimRigidBodyYaml
    added_mass: _SimAddedMassYaml
    damping: _SimDampingYaml
    lift: _SimLiftYaml
    thrusters: _SimThrustersYaml


@dataclass(frozen=True)
class _SimVehicleYaml:
    name: str
    reduced_model: Any  # validated by load_vehicle
    actuators: Any  # validated by load_vehicle
    sim: _SimYaml
    description: str = ""


@dataclass(frozen=True)
class SimVehicleParams:
    """6-DoF simulation model (3-1)-(3-17) of a vehicle (the ``sim:`` section of its YAML file).

    Body frame {b} FRD with its origin at the centre of gravity (as (3-8) assumes); the centre of
    buoyancy lies ``metacentric_height_m`` above it. Coefficients use Fossen's / Prestero's (2001)
    symbols and signs (added masses and drags negative). The diagonal damping of surge, heave and
    yaw and the effective inertias are the reduced model's (``reduced``), so that with roll, pitch
    and sway suppressed and without the off-diagonal terms the model is (3-18)-(3-21).

    Attributes
    ----------
    reduced : VehicleParams
        The planning model the simulation model reduces to.
    mass_kg, inertia_xx_kg_m2, inertia_yy_kg_m2, inertia_zz_kg_m2 : float
        m, I_x, I_y, I_z of M_RB (3-8).
    weight_n, buoyancy_n : float
        W = m g and B (N).
    metacentric_height_m : float
        BG = z_g - z_b (m) of (3-15).
    nose_x_m : float
        Nose position ahead of the origin along x_b (m), for the capture check.
    x_udot ... n_vdot : float
        Added mass M_A (3-9) with the sway-yaw / heave-pitch couplings (kg, kg m, kg m^2).
    x_u ... n_rr : float
        Diagonal damping D(V) (3-14): linear and quadratic coefficient per axis.
    y_uv ... n_vv : float
        Body and fin lift and cross-flow drag (the parts of Prestero's combined terms that are not
        added mass): Y_uv u v, Z_uw u w, M_uw u w, N_uv u v, Y_ur u r, Z_uq u q, M_uq u q,
        N_ur u r, Y_r|r| r|r|, Z_q|q| q|q|, M_w|w| w|w|, N_v|v| v|v|.
    thruster_time_constant_s : float
        First-order lag of every thruster (s).
    main_max_thrust_n : float
        Saturation of the main propeller (N).
    lateral_fore_x_m, lateral_aft_x_m, lateral_max_thrust_n : float
        Lateral tunnel-thruster pair (sway force, yaw moment): positions on x_b (m), saturation (N).
    vertical_fore_x_m, vertical_aft_x_m, vertical_max_thrust_n : float
        Vertical tunnel-thruster pair (heave force, pitch moment).
    source : Path or None
    """

    reduced: VehicleParams
    mass_kg: float
    inertia_xx_kg_m2: float
    inertia_yy_kg_m2: float
    inertia_zz_kg_m2: float
    weight_n: float
    buoyancy_n: float
    metacentric_height_m: float
    nose_x_m: float
    x_udot: float
    y_vdot: float
    z_wdot: float
    k_pdot: float
    m_qdot: float
    n_rdot: float
    y_rdot: float
    z_qdot: float
    m_wdot: float
    n_vdot: float
    x_u: float
    x_uu: float
    y_v: float
    y_vv: float
    z_w: float
    z_ww: float
    k_p: float
    k_pp: float
    m_q: float
    m_qq: float
    n_r: float
    n_rr: float
    y_uv: float
    z_uw: float
    m_uw: float
    n_uv: float
    y_ur: float
    z_uq: float
    m_uq: float
    n_ur: float
    y_rr: float
    z_qq: float
    m_ww: float
    n_vv: float
    thruster_time_constant_s: float
    main_max_thrust_n: float
    lateral_fore_x_m: float
    lateral_aft_x_m: float
    lateral_max_thrust_n: float
    vertical_fore_x_m: float
    vertical_aft_x_m: float
    vertical_max_thrust_n: float
    pitch_hold_stiffness_nm_rad: float
    pitch_hold_damping_nm_s_rad: float
    source: Path | None = None

    #: Names of the hydrodynamic coefficients (added mass, damping, lift) that the uncertainty
    #: knob of the simulator scales.
    HYDRODYNAMIC_FIELDS: typing.ClassVar[tuple[str, ...]] = (
        "x_udot",
        "y_vdot",
        "z_wdot",
        "k_pdot",
        "m_qdot",
        "n_rdot",
        "y_rdot",
        "z_qdot",
        "m_wdot",
        "n_vdot",
        "x_u",
        "x_uu",
        "y_v",
        "y_vv",
        "z_w",
        "z_ww",
        "k_p",
        "k_pp",
        "m_q",
        "m_qq",
        "n_r",
        "n_rr",
        "y_uv",
        "z_uw",
        "m_uw",
        "n_uv",
        "y_ur",
        "z_uq",
        "m_uq",
        "n_ur",
        "y_rr",
        "z_qq",
        "m_ww",
        "n_vv",
    )

    @property
    def generalised_thrust_limits(self) -> NDArray[np.float64]:
        """[Tu, Tw, Tr] the thrusters can deliver at most (N, N, N m): main saturation, both
        vertical thrusters at saturation, the lateral pair at saturation times its lever arm."""
        lever = self.lateral_fore_x_m - self.lateral_aft_x_m
        return np.array(
            [
                self.main_max_thrust_n,
                2.0 * self.vertical_max_thrust_n,
                lever * self.lateral_max_thrust_n,
            ]
        )


def _check_equal(
    path: Path, key: str, got: float, want: float, what: str, theirs: str, why: str
) -> None:
    """A value implied by the sim section must equal the guidance model's ``theirs`` (to 1e-6)."""
    if abs(got - want) > 1e-6 * max(1.0, abs(want)):
        raise ConfigError(
            path,
            key,
            f"{what} = {format_number(got)} differs from {theirs} {format_number(want)}; {why}",
        )


def _check_reduction(path: Path, key: str, got: float, want: float, what: str) -> None:
    """The 6-DoF value implied by the sim section must equal the reduced model's (to 1e-6)."""
    _check_equal(
        path,
        key,
        got,
        want,
        what,
        "the reduced model's",
        "the 6-DoF model must reduce to (3-18)-(3-21)",
    )


def _check_actuators(params: SimVehicleParams, path: Path) -> None:
    """The generalised limits and the time constant of the simulated thrusters must be the
    vehicle's ``actuators:`` (what the guidance knows of them)."""
    actuators = params.reduced.actuators
    limits = params.generalised_thrust_limits
    why = "the simulated thrusters must be the vehicle's actuators"
    for got, key, what, name in (
        (limits[0], "main_max_thrust_n", "Tu limit", "max_surge_thrust_n"),
        (limits[1], "vertical.max_thrust_n", "Tw limit (2 x vertical)", "max_heave_thrust_n"),
        (limits[2], "lateral.max_thrust_n", "Tr limit (lever x lateral)", "max_yaw_moment_nm"),
        (
            params.thruster_time_constant_s,
            "time_constant_s",
            "thruster time constant",
            "thruster_time_constant_s",
        ),
    ):
        _check_equal(
            path,
            f"sim.thrusters.{key}",
            float(got),
            getattr(actuators, name),
            what,
            f"actuators.{name}",
            why,
        )


def load_sim_vehicle(name_or_path: str | Path, config_dir: Path | None = None) -> SimVehicleParams:
    """Load the 6-DoF simulation model (3-1)-(3-17) of a vehicle: its file's ``sim:`` section.

    Sections: ``rigid_body`` (mass, inertias, gravity, net buoyancy B - W, metacentric height,
    nose position), ``added_mass`` (the diagonal of (3-9), <= 0, and the sway-yaw / heave-pitch
    couplings), ``damping`` (linear and quadratic drag of sway, roll and pitch, <= 0; surge, heave
    and yaw are taken from ``reduced_model``), ``lift`` (body/fin lift and cross-flow drag) and
    ``thrusters`` (lag time constant, saturations, pair positions on x_b, pitch-hold gains). The
    effective inertias m - X_udot, m - Z_wdot and I_z - N_rdot must equal the reduced model's
    ``mass_surge_kg``, ``mass_heave_kg`` and ``inertia_yaw_kg_m2``, and the generalised thrust
    limits and the time constant of the thrusters the vehicle's ``actuators:`` section.

    Parameters
    ----------
    name_or_path : str or Path
        Vehicle name (``<config_dir>/vehicles/<name>.yaml``) or path.
    config_dir : Path, optional
        Configuration directory; :func:`default_config_dir` if None.

    Returns
    -------
    SimVehicleParams

    Raises
    ------
    ConfigError
        Missing file or ``sim`` section, invalid values, or a sim section that does not reduce
        to the reduced model or whose thrusters are not the vehicle's ``actuators``.
    """
    reduced = load_vehicle(name_or_path, config_dir)
    path = typing.cast(Path, reduced.source)  # load_vehicle sets the file it read
    raw = from_mapping(_SimVehicleYaml, read_yaml(path), path, "")
    s = raw.sim
    rb, am, d, lift, th = s.rigid_body, s.added_mass, s.damping, s.lift, s.thrusters
    _check_reduction(
        path,
        "sim.added_mass.x_udot_kg",
        rb.mass_kg - am.x_udot_kg,
        reduced.mass_surge_kg,
        "m - X_udot",
    )
    _check_reduction(
        path,
        "sim.added_mass.z_wdot_kg",
        rb.mass_kg - am.z_wdot_kg,
        reduced.mass_heave_kg,
        "m - Z_wdot",
    )
    _check_reduction(
        path,
        "sim.added_mass.n_rdot_kg_m2",
        rb.inertia_zz_kg_m2 - am.n_rdot_kg_m2,
        reduced.inertia_yaw_kg_m2,
        "I_z - N_rdot",
    )
    weight = rb.mass_kg * rb.gravity_m_s2
    params = SimVehicleParams(
        reduced=reduced,
        mass_kg=rb.mass_kg,
        inertia_xx_kg_m2=rb.inertia_xx_kg_m2,
        inertia_yy_kg_m2=rb.inertia_yy_kg_m2,
        inertia_zz_kg_m2=rb.inertia_zz_kg_m2,
        weight_n=weight,
        buoyancy_n=weight + rb.net_buoyancy_n,
        metacentric_height_m=rb.metacentric_height_m,
        nose_x_m=rb.nose_x_m,
        x_udot=am.x_udot_kg,
        y_vdot=am.y_vdot_kg,
        z_wdot=am.z_wdot_kg,
        k_pdot=am.k_pdot_kg_m2,
        m_qdot=am.m_qdot_kg_m2,
        n_rdot=am.n_rdot_kg_m2,
        y_rdot=am.y_rdot_kg_m,
        z_qdot=am.z_qdot_kg_m,
        m_wdot=am.m_wdot_kg_m,
        n_vdot=am.n_vdot_kg_m,
        x_u=reduced.x_u,
        x_uu=reduced.x_uu,
        y_v=d.sway_linear_kg_s,
        y_vv=d.sway_quadratic_kg_m,
        z_w=reduced.z_w,
        z_ww=reduced.z_ww,
        k_p=d.roll_linear_kg_m2_s,
        k_pp=d.roll_quadratic_kg_m2,
        m_q=d.pitch_linear_kg_m2_s,
        m_qq=d.pitch_quadratic_kg_m2,
        n_r=reduced.n_r,
        n_rr=reduced.n_rr,
        y_uv=lift.y_uv_kg_m,
        z_uw=lift.z_uw_kg_m,
        m_uw=lift.m_uw_kg,
        n_uv=lift.n_uv_kg,
        y_ur=lift.y_ur_kg,
        z_uq=lift.z_uq_kg,
        m_uq=lift.m_uq_kg_m,
        n_ur=lift.n_ur_kg_m,
        y_rr=lift.y_rr_kg_m,
        z_qq=lift.z_qq_kg_m,
        m_ww=lift.m_ww_kg,
        n_vv=lift.n_vv_kg,
        thruster_time_constant_s=th.time_constant_s,
        main_max_thrust_n=th.main_max_thrust_n,
        lateral_fore_x_m=th.lateral.fore_x_m,
        lateral_aft_x_m=th.lateral.aft_x_m,
        lateral_max_thrust_n=th.lateral.max_thrust_n,
        vertical_fore_x_m=th.vertical.fore_x_m,
        vertical_aft_x_m=th.vertical.aft_x_m,
        vertical_max_thrust_n=th.vertical.max_thrust_n,
        pitch_hold_stiffness_nm_rad=th.pitch_hold.stiffness_nm_rad,
        pitch_hold_damping_nm_s_rad=th.pitch_hold.damping_nm_s_rad,
        source=path,
    )
    _check_actuators(params, path)
    return params
