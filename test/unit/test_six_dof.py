"""Tests of the 6-DoF simulator core (auv_dock_sim.core) against independent truths: skew-symmetry
of C(nu), energy balance (dissipation with damping, conservation without), the reduction to the
planner's model (3-18)-(3-21), RK4 against solve_ivp, thruster allocation and lag, the environment
(noise, uncertainty) and the sim section of the vehicle file."""

from __future__ import annotations

import dataclasses
import math
import pickle
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp

from auv_dock_guidance.core.config import ConfigError, load_vehicle
from auv_dock_guidance.core.model import Current, reduced_dynamics
from auv_dock_sim.core.environment import (
    ConstantCurrent,
    NavigationNoise,
    navigation_noise,
    perturb_hydrodynamics,
)
from auv_dock_sim.core.integrators import rk4_integrate, rk4_step
from auv_dock_sim.core.sim_params import SimVehicleParams, load_sim_vehicle
from auv_dock_sim.core.six_dof import (
    SixDofCoefficients,
    coriolis_matrix,
    damping_matrix,
    kinematics_matrix,
    kinetic_energy,
    lift_forces,
    mass_matrix,
    potential_energy,
    restoring_forces,
    six_dof_dynamics,
    six_dof_rhs,
)
from auv_dock_sim.core.thrusters import ThrusterLayout
from auv_dock_sim.core.vehicle import (
    SimulatedVehicle,
    _plant_step_compilation,
    initial_plant_state,
    plant_parameters,
    plant_rhs,
    plant_step_function,
)

VEHICLE_FILE = Path(__file__).resolve().parents[2] / "config" / "vehicles" / "flinders_auv.yaml"

#: The off-diagonal hydrodynamic terms that the reduction (thesis 3.1.2) drops.
OFF_DIAGONAL = (
    "y_rdot",
    "n_vdot",
    "z_qdot",
    "m_wdot",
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
LIFT = OFF_DIAGONAL[4:]
DAMPING = ("x_u", "x_uu", "y_v", "y_vv", "z_w", "z_ww", "k_p", "k_pp", "m_q", "m_qq", "n_r", "n_rr")


@pytest.fixture(scope="module")
def sim() -> SimVehicleParams:
    return load_sim_vehicle("flinders_auv")


def _zeroed(p: SimVehicleParams, names: tuple[str, ...]) -> SimVehicleParams:
    return dataclasses.replace(p, **{n: 0.0 for n in names})


def _random_state(rng: np.random.Generator) -> np.ndarray:
    return np.concatenate(
        [
            rng.uniform(-50, 50, 3),
            rng.uniform(-0.6, 0.6, 2),
            rng.uniform(-3, 3, 1),
            rng.uniform(-1.0, 1.0, 3),
            rng.uniform(-0.5, 0.5, 3),
        ]
    )


# -- structure ---------------------------------------------------------------------------------


def test_coriolis_is_skew_symmetric_and_does_no_work(sim: SimVehicleParams) -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        nu = rng.uniform(-2.0, 2.0, 6)
        c = coriolis_matrix(nu, sim)
        np.testing.assert_allclose(c, -c.T, atol=1e-12)
        assert abs(nu @ c @ nu) < 1e-10


def test_mass_matrix_symmetric_positive_definite_and_reduced_diagonal(
    sim: SimVehicleParams,
) -> None:
    m = mass_matrix(sim)
    np.testing.assert_allclose(m, m.T)
    assert np.all(np.linalg.eigvalsh(m) > 0)
    red = sim.reduced
    assert (m[0, 0], m[2, 2], m[5, 5]) == pytest.approx(
        (red.mass_surge_kg, red.mass_heave_kg, red.inertia_yaw_kg_m2), rel=1e-12
    )


def test_kinematics_matrix_rotation_is_orthonormal() -> None:
    rng = np.random.default_rng(4)
    for _ in range(20):
        eta = np.concatenate([np.zeros(3), rng.uniform(-1.2, 1.2, 3)])
        rot = kinematics_matrix(eta)[:3, :3]
        np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(rot) == pytest.approx(1.0)


def test_scalar_rhs_matches_matrix_form(sim: SimVehicleParams) -> None:
    """The fast scalar right-hand side is the matrix form (3-17), term by term, for perturbed
    coefficients too (every coefficient distinct from its mirror)."""
    rng = np.random.default_rng(5)
    params = [
        sim,
        perturb_hydrodynamics(sim, 0.3, rng),
        dataclasses.replace(sim, buoyancy_n=sim.weight_n + 7.0),
    ]
    for p in params:
        k = SixDofCoefficients.from_params(p)
        for _ in range(30):
            s, tau, c = _random_state(rng), rng.uniform(-30, 30, 6), rng.uniform(-0.5, 0.5, 3)
            fast = six_dof_rhs(s.tolist(), tau.tolist(), k, *c)
            np.testing.assert_allclose(fast, six_dof_dynamics(s, tau, p, c), rtol=1e-11, atol=1e-11)


def test_restoring_forces_upright_zero_and_righting(sim: SimVehicleParams) -> None:
    assert np.allclose(restoring_forces(np.zeros(6), sim), 0.0)
    g = restoring_forces(np.array([0, 0, 0, 0.1, 0.2, 0.0]), sim)
    assert g[3] > 0 and g[4] > 0  # tau = -g: righting moments oppose roll and pitch
    buoyant = dataclasses.replace(sim, buoyancy_n=sim.weight_n + 7.0)
    assert restoring_forces(np.zeros(6), buoyant)[2] == pytest.approx(7.0)  # -g: 7 N upwards


# -- energy ------------------------------------------------------------------------------------


def _energy(s: np.ndarray, p: SimVehicleParams) -> float:
    return kinetic_energy(s[6:12], p) + potential_energy(s[:6], p)


def _free_motion(p: SimVehicleParams, s0: np.ndarray, t_end: float) -> np.ndarray:
    sol = solve_ivp(
        lambda t, s: six_dof_dynamics(s, np.zeros(6), p),
        (0.0, t_end),
        s0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-12,
        dense_output=False,
        t_eval=np.linspace(0.0, t_end, 201),
    )
    assert sol.success
    return sol.y.T


def test_energy_conserved_without_damping_and_lift(sim: SimVehicleParams) -> None:
    """Still water, no thrust: with D = 0 and no lift, T + V (kinetic incl. added mass, plus the
    metacentric potential) is constant: C(nu) does no work and g derives from V."""
    p = _zeroed(sim, DAMPING + LIFT)
    s0 = np.concatenate([np.zeros(3), [0.3, -0.2, 0.5], [0.8, 0.2, -0.3, 0.6, -0.2, 0.3]])
    traj = _free_motion(p, s0, 30.0)
    energies = np.array([_energy(s, p) for s in traj])
    assert np.ptp(energies) < 1e-7 * energies[0]
    assert np.ptp(traj[:, 9]) > 0.1  # it did move (roll rate oscillates)


def test_energy_decays_with_damping(sim: SimVehicleParams) -> None:
    """With the damping (and without the lift, which is not dissipative term by term), T + V never
    grows and loses most of its value; with the lift on it still ends far below its start."""
    s0 = np.concatenate([np.zeros(3), [0.3, -0.2, 0.5], [0.8, 0.2, -0.3, 0.6, -0.2, 0.3]])
    p = _zeroed(sim, LIFT)
    energies = np.array([_energy(s, p) for s in _free_motion(p, s0, 30.0)])
    assert np.all(np.diff(energies) <= 1e-9 * energies[0])
    assert energies[-1] < 0.1 * energies[0]
    full = np.array([_energy(s, sim) for s in _free_motion(sim, s0, 30.0)])
    assert full[-1] < 0.1 * full[0]


def test_energy_rate_is_minus_damping_power(sim: SimVehicleParams) -> None:
    """d/dt (T + V) = nu^T (tau + tau_lift - D nu) exactly (M symmetric, C skew)."""
    rng = np.random.default_rng(6)
    for _ in range(20):
        s, tau = _random_state(rng), rng.uniform(-20, 20, 6)
        sdot = six_dof_dynamics(s, tau, sim)
        nu, eta = s[6:], s[:6]
        grad_v = np.zeros(6)
        for j in (2, 3, 4):  # V depends on z, phi, theta
            d = np.zeros(6)
            d[j] = 1e-6
            grad_v[j] = (potential_energy(eta + d, sim) - potential_energy(eta - d, sim)) / 2e-6
        rate = nu @ mass_matrix(sim) @ sdot[6:] + grad_v @ sdot[:6]
        power = nu @ (tau + lift_forces(nu, sim) - damping_matrix(nu, sim) @ nu)
        assert rate == pytest.approx(power, rel=1e-6, abs=1e-7)


# -- reduction to the planner's model ----------------------------------------------------------


def _suppressed_rhs(p: SimVehicleParams, thrust, current: Current):
    """The 6-DoF model with roll, pitch and sway suppressed (v = p = q = phi = theta = 0 held by
    constraint forces): the surge, heave and yaw rows of (3-17) in the 7-state [x, y, z, psi, u, w, r]."""
    m = mass_matrix(p)

    def f(t: float, x7: np.ndarray) -> np.ndarray:
        s = np.array([x7[0], x7[1], x7[2], 0.0, 0.0, x7[3], x7[4], 0.0, x7[5], 0.0, 0.0, x7[6]])
        nu = s[6:]
        tu, tw, tr = thrust(t)
        tau = np.array([tu, 0.0, tw, 0.0, 0.0, tr])
        force = (
            tau
            + lift_forces(nu, p)
            - coriolis_matrix(nu, p) @ nu
            - damping_matrix(nu, p) @ nu
            - restoring_forces(s[:6], p)
        )
        eta_dot = kinematics_matrix(s[:6]) @ nu
        return np.array(
            [
                eta_dot[0] + current.north,
                eta_dot[1] + current.east,
                eta_dot[2],
                eta_dot[5],
                force[0] / m[0, 0],
                force[2] / m[2, 2],
                force[5] / m[5, 5],
            ]
        )

    return f


def _thrust(t: float) -> tuple[float, float, float]:
    """A docking-like thrust history: surge near cruise, heave and yaw manoeuvres."""
    return (8.0 + 3.0 * math.sin(0.1 * t), 4.0 * math.sin(0.15 * t), 2.0 * math.sin(0.2 * t))


def _compare_with_reduced(p: SimVehicleParams) -> tuple[np.ndarray, np.ndarray]:
    current = Current(0.25, 0.25)
    x0 = np.array([50.0, 50.0, 5.0, math.radians(10), 0.3, 0.0, 0.0])
    t = np.linspace(0.0, 60.0, 301)
    six = solve_ivp(
        _suppressed_rhs(p, _thrust, current),
        (0, 60),
        x0,
        t_eval=t,
        method="DOP853",
        rtol=1e-11,
        atol=1e-11,
    )
    red = solve_ivp(
        lambda tt, x: reduced_dynamics(x, np.array(_thrust(tt)), p.reduced, current),
        (0, 60),
        x0,
        t_eval=t,
        method="DOP853",
        rtol=1e-11,
        atol=1e-11,
    )
    assert six.success and red.success
    return six.y.T, red.y.T


def test_suppressed_model_without_off_diagonal_terms_is_the_reduced_model(
    sim: SimVehicleParams,
) -> None:
    """Roll, pitch and sway suppressed and the off-diagonal terms dropped (the assumptions of
    thesis 3.1.2): the 6-DoF surge/heave/yaw response is (3-18)-(3-21) to integration accuracy."""
    six, red = _compare_with_reduced(_zeroed(sim, OFF_DIAGONAL))
    np.testing.assert_allclose(six, red, atol=1e-7)
    assert np.ptp(red[:, 6]) > 0.2 and np.ptp(red[:, 5]) > 0.05  # the manoeuvre excites yaw, heave


def test_suppressed_full_model_stays_close_to_the_reduced_model(sim: SimVehicleParams) -> None:
    """With Prestero's off-diagonal terms kept, the suppressed 6-DoF response differs from the
    planner's only by what they add (heave lift Z_uw u w, yaw N_ur u r, surge X_rr r^2): surge
    matches to 1 % and yaw rate to 6 % of their peaks, while heave is damped noticeably more (the
    lift: ~21 % lower peak here) - the model mismatch the controller must absorb. Measured
    bounds (0.2 %, 4.5 %), not a claim of equality."""
    six, red = _compare_with_reduced(sim)
    assert np.max(np.abs(six[:, 4] - red[:, 4])) < 0.01 * np.max(np.abs(red[:, 4]))
    assert np.max(np.abs(six[:, 6] - red[:, 6])) < 0.06 * np.max(np.abs(red[:, 6]))
    heave_ratio = np.max(np.abs(six[:, 5])) / np.max(np.abs(red[:, 5]))
    assert 0.6 < heave_ratio < 0.95


# -- integrator --------------------------------------------------------------------------------


def test_rk4_is_fourth_order() -> None:
    f = lambda t, x: [-x[0] + math.sin(t)]  # noqa: E731
    exact = lambda t: 1.5 * math.exp(-t) + 0.5 * (math.sin(t) - math.cos(t))  # noqa: E731
    errors = []
    for h in (0.1, 0.05, 0.025):
        x = rk4_integrate(f, 0.0, [1.0], h, int(round(4.0 / h)))[-1]
        errors.append(abs(x[0] - exact(4.0)))
    assert errors[0] / errors[1] == pytest.approx(16.0, rel=0.15)
    assert errors[1] / errors[2] == pytest.approx(16.0, rel=0.15)


def test_rk4_at_the_control_period_agrees_with_solve_ivp(sim: SimVehicleParams) -> None:
    """The plant (6-DoF + thruster lag) integrated by RK4 at the 20 Hz control period matches
    DOP853 at rtol 1e-11 to 1e-6 (smooth thrust commands, so both integrate the same ODE)."""
    vehicle = SimulatedVehicle(sim)
    layout = vehicle.layout
    current = (0.25, 0.25, 0.0)
    x0 = initial_plant_state(
        np.array([50.0, 50.0, 5.0, 0.2, 0.4, 0.0, 0.0]), layout.command([8.0, 0.0, 0.0])
    )
    h, steps = 0.05, 400

    def f(t: float, s) -> list[float]:
        return vehicle.rhs(s, layout.command(_thrust(3.0 * t), theta=0.0), current)

    x = rk4_integrate(f, 0.0, x0, h, steps)[-1]
    sol = solve_ivp(f, (0.0, steps * h), x0, method="DOP853", rtol=1e-11, atol=1e-11)
    assert sol.success
    np.testing.assert_allclose(x, sol.y[:, -1], atol=1e-6)
    assert np.linalg.norm(np.array(x[:3]) - x0[:3]) > 5.0
    assert abs(x[5] - x0[5]) > 0.1


def test_vehicle_step_is_rk4_of_the_python_rhs_to_the_bit(sim: SimVehicleParams) -> None:
    """The CasADi step (its buffer, the SX graph built from :func:`plant_rhs`) gives the numbers
    RK4 over the Python right-hand side gives, to the bit, on random states, commands and
    currents, a perturbed vehicle and 1 or 3 substeps; a pickled vehicle steps the same."""
    rng = np.random.default_rng(5)
    vehicle = SimulatedVehicle(perturb_hydrodynamics(sim, 0.2, rng))
    k, layout = vehicle.coefficients, vehicle.layout
    for substeps in (1, 3):
        for _ in range(20):
            x = rng.normal(0.0, 0.3, 17).tolist()
            command = rng.uniform(-20.0, 20.0, 5).tolist()
            current = rng.normal(0.0, 0.2, 3).tolist()
            h = float(rng.uniform(0.01, 0.1))

            def f(_t: float, s, command=command, current=current) -> list[float]:
                return plant_rhs(s, command, k, layout, current)

            expected, dt = x, h / substeps
            for _ in range(substeps):
                expected = rk4_step(f, 0.0, expected, dt)
            assert vehicle.step(0.0, x, command, current, h, substeps) == expected
    copy = pickle.loads(pickle.dumps(vehicle))
    assert copy.step(0.0, x, command, current, h, 3) == vehicle.step(0.0, x, command, current, h, 3)


def test_compiled_plant_step_is_the_virtual_machines_to_the_bit(sim: SimVehicleParams) -> None:
    """The plant step compiled to C (waited for) gives the SX function's numbers, to the bit."""
    rng = np.random.default_rng(6)
    parameters = plant_parameters(
        SixDofCoefficients.from_params(sim), ThrusterLayout.from_params(sim)
    )
    for substeps in (1, 2):
        function = plant_step_function(substeps)
        (compiled,) = _plant_step_compilation(substeps).result()
        assert compiled.is_a("External")
        for _ in range(20):
            args = (rng.normal(0.0, 0.3, 17), rng.uniform(-20.0, 20.0, 5), rng.normal(0.0, 0.2, 3))
            expected = function(*args, parameters, 0.05).nonzeros()
            assert compiled(*args, parameters, 0.05).nonzeros() == expected


def test_rk4_step_matches_the_exponential() -> None:
    out = rk4_step(lambda t, x: [-a for a in x], 0.0, [1.0, 2.0], 0.1)
    np.testing.assert_allclose(out, np.array([1.0, 2.0]) * math.exp(-0.1), rtol=1e-6)


# -- thrusters ---------------------------------------------------------------------------------


def test_allocation_inverts_the_thrust_mapping(sim: SimVehicleParams) -> None:
    layout = ThrusterLayout.from_params(sim)
    lc = layout.allocation_matrix()
    rng = np.random.default_rng(7)
    for _ in range(20):
        tu, tw, tr, pitch = rng.uniform(-10, 10, 4)
        t = layout.allocate(tu, tw, tr, pitch)
        np.testing.assert_allclose(lc @ t, [tu, 0.0, tw, 0.0, pitch, tr], atol=1e-12)
        np.testing.assert_allclose(layout.wrench(t), lc @ t, atol=1e-12)


def test_saturation_is_twice_the_planner_bounds(sim: SimVehicleParams) -> None:
    """Thesis 4.6.5: the SITL's actuators allow about twice the planner's 20 N / 20 N m."""
    layout = ThrusterLayout.from_params(sim)
    np.testing.assert_allclose(sim.generalised_thrust_limits, [40.0, 40.0, 40.0])
    big = layout.generalised(layout.command([100.0, -100.0, 100.0]))
    np.testing.assert_allclose(big, [40.0, -40.0, 40.0])


def test_pitch_hold_keeps_priority_when_heave_saturates(sim: SimVehicleParams) -> None:
    """The heave share is cut, not the pitch moment: with a pitch demand M the pair can still give
    2 (T_max - |M| / lever) of heave."""
    layout = ThrusterLayout.from_params(sim)
    theta = 0.02
    pitch = -sim.pitch_hold_stiffness_nm_rad * theta
    lever = sim.vertical_fore_x_m - sim.vertical_aft_x_m
    t = layout.command([0.0, -100.0, 0.0], theta=theta)
    assert max(abs(a) for a in t) <= sim.vertical_max_thrust_n + 1e-12
    _, _, z, _, m, _ = layout.wrench(t)
    assert m == pytest.approx(pitch)
    assert z == pytest.approx(-2.0 * (sim.vertical_max_thrust_n - abs(pitch) / lever))


def test_thruster_lag_is_first_order(sim: SimVehicleParams) -> None:
    """A step command reaches 1 - 1/e of its value after one time constant."""
    vehicle = SimulatedVehicle(sim)
    tau = sim.thruster_time_constant_s
    x = initial_plant_state(np.zeros(7), [0.0] * 5)
    command = vehicle.layout.command([10.0, 0.0, 0.0])
    h = tau / 20
    for k in range(20):
        x = vehicle.step(k * h, x, command, (0.0, 0.0, 0.0), h)
    assert x[12] == pytest.approx(10.0 * (1 - math.exp(-1.0)), rel=1e-6)


# -- environment -------------------------------------------------------------------------------


def test_uncertainty_scales_each_hydrodynamic_coefficient(sim: SimVehicleParams) -> None:
    p1 = perturb_hydrodynamics(sim, 0.1, np.random.default_rng(11))
    p2 = perturb_hydrodynamics(sim, 0.1, np.random.default_rng(11))
    assert p1 == p2
    ratios = [
        getattr(p1, n) / getattr(sim, n)
        for n in SimVehicleParams.HYDRODYNAMIC_FIELDS
        if getattr(sim, n) != 0.0
    ]
    assert all(0.9 <= r <= 1.1 for r in ratios) and np.std(ratios) > 0.02
    assert (p1.mass_kg, p1.inertia_zz_kg_m2, p1.buoyancy_n) == (
        sim.mass_kg,
        sim.inertia_zz_kg_m2,
        sim.buoyancy_n,
    )
    assert p1.y_rdot / sim.y_rdot == pytest.approx(p1.n_vdot / sim.n_vdot)
    np.testing.assert_allclose(mass_matrix(p1), mass_matrix(p1).T)
    assert perturb_hydrodynamics(sim, 0.0, np.random.default_rng(1)) == sim
    with pytest.raises(ValueError):
        perturb_hydrodynamics(sim, 1.0, np.random.default_rng(1))


def test_navigation_noise_is_seeded_with_the_configured_statistics() -> None:
    noise = NavigationNoise(
        position_m=0.1,
        depth_m=0.05,
        heading_deg=1.0,
        surge_m_s=0.01,
        heave_m_s=0.02,
        yaw_rate_deg_s=0.5,
        correlation_time_s=2.0,
    )
    a = navigation_noise(noise, 40000, 0.05, np.random.default_rng(2))
    b = navigation_noise(noise, 40000, 0.05, np.random.default_rng(2))
    np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(a.std(axis=0), noise.sigmas, rtol=0.15)
    lag1 = np.corrcoef(a[:-1, 0], a[1:, 0])[0, 1]
    assert lag1 == pytest.approx(math.exp(-0.05 / 2.0), abs=0.01)
    white = navigation_noise(
        dataclasses.replace(noise, correlation_time_s=0.0), 40000, 0.05, np.random.default_rng(2)
    )
    assert abs(np.corrcoef(white[:-1, 0], white[1:, 0])[0, 1]) < 0.03
    assert np.all(navigation_noise(NavigationNoise(), 10, 0.05, np.random.default_rng(0)) == 0)


def test_constant_current() -> None:
    np.testing.assert_array_equal(ConstantCurrent(0.25, -0.1)(np.zeros(3), 5.0), [0.25, -0.1, 0.0])


# -- configuration -----------------------------------------------------------------------------


def test_sim_section_values_and_reduction(sim: SimVehicleParams) -> None:
    red = load_vehicle("flinders_auv")
    assert sim.reduced == red
    assert (sim.x_u, sim.x_uu, sim.z_w, sim.z_ww, sim.n_r, sim.n_rr) == (
        red.x_u,
        red.x_uu,
        red.z_w,
        red.z_ww,
        red.n_r,
        red.n_rr,
    )
    assert (sim.y_v, sim.y_vv, sim.m_q, sim.m_qq) == (red.z_w, red.z_ww, red.n_r, red.n_rr)
    assert sim.y_vdot == sim.z_wdot and sim.m_qdot == sim.n_rdot
    assert sim.y_rdot == -sim.z_qdot and sim.y_uv == sim.z_uw and sim.m_uw == -sim.n_uv
    assert sim.weight_n == pytest.approx(30.5 * 9.81) and sim.buoyancy_n == sim.weight_n


def _write(tmp_path: Path, data: dict) -> Path:
    path = tmp_path / "v.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_sim_section_that_does_not_reduce_is_rejected(tmp_path: Path) -> None:
    data = yaml.safe_load(VEHICLE_FILE.read_text(encoding="utf-8"))
    data["sim"]["added_mass"]["z_wdot_kg"] = -30.0
    with pytest.raises(ConfigError, match=r"sim\.added_mass\.z_wdot_kg: m - Z_wdot"):
        load_sim_vehicle(_write(tmp_path, data))


def test_sim_section_errors_name_the_key(tmp_path: Path) -> None:
    data = yaml.safe_load(VEHICLE_FILE.read_text(encoding="utf-8"))
    data["sim"]["thrusters"]["lateral"]["aft_x_m"] = 0.3
    with pytest.raises(ConfigError, match=r"sim\.thrusters\.lateral\.aft_x_m: must be < 0"):
        load_sim_vehicle(_write(tmp_path, data))
    del data["sim"]
    with pytest.raises(ConfigError, match=r"sim: required key is missing"):
        load_sim_vehicle(_write(tmp_path, data))
