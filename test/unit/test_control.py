"""Tests of auv_dock_guidance.core.control: the sliding-mode controller behind the traveling
waypoint. Independent truths: the reduced model (3-18)-(3-21) integrated with fixed-step RK4 as the
"perfect" plant, the plan's own thrusts on the plan, the (3-52) tolerances, and the Lipschitz bound
the boundary layer implies."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_dock_guidance.core.config import ConfigError, VehicleParams, default_config_dir
from auv_dock_guidance.core.control import ControllerSettings, DockingController
from auv_dock_guidance.core.idvd import IdvdGenerator
from auv_dock_guidance.core.model import Current, reduced_dynamics
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.result import TrajectoryResult


@pytest.fixture(scope="module")
def settings() -> ControllerSettings:
    return ControllerSettings.load()


def make_controller(
    problem: DockingProblem, settings: ControllerSettings, factor: float = 2.0
) -> DockingController:
    """A controller with actuator limits ``factor`` x the planner's (thesis 4.6.5: about twice)."""
    return DockingController(
        settings, problem.vehicle, factor * problem.thrust_limits, problem.current
    )


def closed_loop(
    controller: DockingController,
    x0: np.ndarray,
    t_end: float,
    vehicle: VehicleParams,
    current: Current,
    substeps: int = 5,
    disturbance: np.ndarray | None = None,
    t_start: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Zero-order-hold control at the controller's rate on the reduced model (fixed-step RK4),
    plus an optional constant unmodelled force ``disturbance`` (3,) (N, N, N m), from the
    controller's time ``t_start``.

    Returns the times (M+1,) (from ``t_start``), states (M+1, 7) and the commands (M, 3)."""
    dt = 1.0 / controller.settings.rate_hz
    n = int(round(t_end / dt))
    h = dt / substeps
    xs = np.empty((n + 1, 7))
    us = np.empty((n, 3))
    xs[0] = x = np.array(x0, dtype=float)
    for i in range(n):
        thrust = controller.command(t_start + i * dt, x).thrust
        us[i] = thrust
        if disturbance is not None:
            thrust = thrust + disturbance
        for _ in range(substeps):
            k1 = reduced_dynamics(x, thrust, vehicle, current)
            k2 = reduced_dynamics(x + 0.5 * h * k1, thrust, vehicle, current)
            k3 = reduced_dynamics(x + 0.5 * h * k2, thrust, vehicle, current)
            k4 = reduced_dynamics(x + h * k3, thrust, vehicle, current)
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        xs[i + 1] = x
    return t_start + np.arange(n + 1) * dt, xs, us


# -------------------------------------------------------------------------------------------------
# Settings
# -------------------------------------------------------------------------------------------------


def test_yaml_sets_every_setting(settings: ControllerSettings) -> None:
    """One source of truth: the shipped YAML names every field (defaults are not relied on)."""
    path = default_config_dir() / "nodes" / "dock_controller.yaml"
    keys = set(yaml.safe_load(path.read_text())["dock_controller"]["ros__parameters"])
    assert keys == {f.name for f in dataclasses.fields(ControllerSettings)}
    assert settings.rate_hz == 20.0 and settings.lookahead_m == 1.0


def test_bad_setting_names_key_and_file(tmp_path: Path) -> None:
    nodes = tmp_path / "nodes"
    nodes.mkdir()
    text = (default_config_dir() / "nodes" / "dock_controller.yaml").read_text()
    (nodes / "dock_controller.yaml").write_text(text.replace("lookahead_m: 1.0", "lookahead_m: -1"))
    with pytest.raises(ConfigError, match=r"dock_controller.ros__parameters.lookahead_m"):
        ControllerSettings.load(tmp_path)


# -------------------------------------------------------------------------------------------------
# Control law
# -------------------------------------------------------------------------------------------------


def test_on_the_reference_the_command_is_the_reference_thrust(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    ctrl = make_controller(s1_problem, settings)
    ctrl.set_reference_from_result(s1_result, t0=100.0)
    path = ctrl.reference
    assert path is not None
    lead = settings.actuator_lag_s + 0.5 / settings.rate_hz  # feed-forward lead
    for k in range(0, path.plan_end_index, 97):
        tau = k * path.step_s
        cmd = ctrl.command(100.0 + tau, path.states[k])
        np.testing.assert_allclose(cmd.thrust, path.thrust_at_time(tau + lead), atol=1e-9)
        assert cmd.cross_track_m < 1e-9
        assert np.linalg.norm(cmd.waypoint - path.positions[k]) == pytest.approx(1.0, abs=1e-9)


def test_saturation_is_respected(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    fraction = 0.2
    ctrl = make_controller(
        s1_problem, dataclasses.replace(settings, thrust_limit_fraction=fraction)
    )
    ctrl.set_reference_from_result(s1_result)
    limits = fraction * 2.0 * s1_problem.thrust_limits
    rng = np.random.default_rng(1)
    hit = np.zeros(3, dtype=bool)
    for k in range(400):
        state = s1_result.x[min(k // 8, s1_result.t.size - 1)].copy()
        state += rng.normal(scale=[3.0, 3.0, 2.0, 1.5, 1.0, 0.5, 0.5])
        thrust = ctrl.command(0.05 * k, state).thrust
        assert np.all(np.abs(thrust) <= limits + 1e-12)
        hit |= np.isclose(np.abs(thrust), limits)
    assert hit.all()  # the test does reach every limit


@pytest.mark.parametrize("axis, column", [(0, 4), (1, 5), (2, 6)])
def test_boundary_layer_gives_continuous_commands(
    s1_problem: DockingProblem,
    s1_result: TrajectoryResult,
    settings: ControllerSettings,
    axis: int,
    column: int,
) -> None:
    """Thrust against velocity error through the sliding surface: inside the layer its slope is
    M (lambda + k / phi) + |dD/dv|; with a vanishing layer the same sweep jumps by ~2 M k."""
    v = s1_problem.vehicle
    inertia = [v.mass_surge_kg, v.mass_heave_kg, v.inertia_yaw_kg_m2][axis]
    lam = [settings.surge_lambda_1_s, settings.heave_lambda_1_s, settings.yaw_lambda_1_s][axis]
    gain = [
        settings.surge_gain_m_s2,
        settings.heave_gain_m_s2,
        math.radians(settings.yaw_gain_deg_s2),
    ][axis]
    phi = [
        settings.surge_boundary_layer_m_s,
        settings.heave_boundary_layer_m_s,
        math.radians(settings.yaw_boundary_layer_deg_s),
    ][axis]
    drag_slope = [
        abs(v.x_u) + 2 * abs(v.x_uu) * 1.5,
        abs(v.z_w) + 2 * abs(v.z_ww) * 0.5,
        abs(v.n_r) + 2 * abs(v.n_rr) * 0.5,
    ][axis]

    def sweep(layer_scale: float) -> np.ndarray:
        s = dataclasses.replace(
            settings,
            **{
                [
                    "surge_boundary_layer_m_s",
                    "heave_boundary_layer_m_s",
                    "yaw_boundary_layer_deg_s",
                ][axis]: [
                    settings.surge_boundary_layer_m_s,
                    settings.heave_boundary_layer_m_s,
                    settings.yaw_boundary_layer_deg_s,
                ][axis]
                * layer_scale
            },
        )
        ctrl = DockingController(s, v, 100.0 * s1_problem.thrust_limits, s1_problem.current)
        ctrl.set_reference_from_result(s1_result)
        path = ctrl.reference
        assert path is not None
        k = 800
        base = path.states[k].copy()
        out = []
        for dv in np.linspace(-3 * phi, 3 * phi, 600):  # no sample at sigma = 0
            state = base.copy()
            state[column] += dv
            out.append(ctrl.command(k * path.step_s, state).thrust[axis])
        return np.array(out)

    step = 6 * phi / 599
    smooth = sweep(1.0)
    bound = (inertia * (lam + gain / phi) + drag_slope) * step
    assert np.abs(np.diff(smooth)).max() <= bound * 1.001
    assert np.abs(np.diff(sweep(1e-6))).max() > 1.5 * inertia * gain  # the switch without a layer


def test_los_turns_toward_the_path(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    ctrl = make_controller(s1_problem, settings)
    ctrl.set_reference_from_result(s1_result)
    path = ctrl.reference
    assert path is not None
    k = 1200
    psi = path.states[k, 3]
    left = np.array([math.sin(psi), -math.cos(psi), 0.0])  # port side in NED
    yaw = []
    for side in (+1.0, -1.0):
        state = path.states[k].copy()
        state[:3] += 0.3 * side * left
        ctrl.reset()
        ctrl.set_reference_from_result(s1_result)
        yaw.append(ctrl.command(k * path.step_s, state).thrust[2] - path.thrusts[k, 2])
    assert yaw[0] > 0.0 > yaw[1]  # port of the path: turn starboard


def test_reference_times_are_relative_to_t0(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    a, b = make_controller(s1_problem, settings), make_controller(s1_problem, settings)
    a.set_reference_from_result(s1_result, t0=0.0)
    b.set_reference(s1_result.t + 5.0, s1_result.x, s1_result.u, t0=995.0)  # nodes at 5 s .. tf + 5
    state = s1_result.x[20] + np.array([0.2, -0.1, 0.1, 0.05, 0.02, 0.0, 0.0])
    tau = float(s1_result.t[20]) + 0.5
    ta = a.command(tau, state).thrust
    tb = b.command(1000.0 + tau, state).thrust
    np.testing.assert_allclose(ta, tb, atol=0.05)  # sampler vs spline of the nodes only


# -------------------------------------------------------------------------------------------------
# Closed loop on the perfect model (the test)
# -------------------------------------------------------------------------------------------------


def test_perfect_model_tracks_s1_to_centimetres(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    """Reduced model in the S1 current, 20 Hz zero-order hold, start on the plan; the controller is
    told the plant has no thruster lag. Measured (bench/bench_controller.py): max position error
    0.05 mm, arrival 0.03 mm and 0.008 deg."""
    ctrl = make_controller(s1_problem, dataclasses.replace(settings, actuator_lag_s=0.0))
    ctrl.set_reference_from_result(s1_result)
    t, xs, us = closed_loop(
        ctrl, s1_result.x[0], s1_result.tf, s1_problem.vehicle, s1_problem.current
    )
    ref, _ = s1_result.sample(t)
    position_error = np.linalg.norm(xs[:, :3] - ref[:, :3], axis=1)
    assert position_error.max() < 0.002, f"max tracking error {position_error.max():.5f} m"
    final = s1_problem.final_state()
    station = s1_problem
    assert np.linalg.norm(xs[-1, :3] - final[:3]) <= 0.15
    assert abs(math.degrees(math.remainder(xs[-1, 3] - final[3], 2 * math.pi))) <= 2.0
    assert abs(xs[-1, 4] - final[4]) <= 0.02 and abs(xs[-1, 5]) <= 0.02
    assert abs(math.degrees(xs[-1, 6])) <= 6.0
    assert np.all(np.abs(us) <= 2.0 * station.thrust_limits)


def test_perfect_model_recovers_from_an_offset_start(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    """Start 2 m to port, 1 m shallow, 20 deg off and 0.1 m/s slow: the (3-52) position and heading
    tolerances hold at arrival and the target ones (0.15 m, 2 deg) too."""
    ctrl = make_controller(s1_problem, dataclasses.replace(settings, actuator_lag_s=0.0))
    ctrl.set_reference_from_result(s1_result)
    x0 = s1_result.x[0].copy()
    psi = x0[3]
    x0[:3] += [2.0 * math.sin(psi), -2.0 * math.cos(psi), -1.0]
    x0[3] += math.radians(20.0)
    x0[4] -= 0.1
    t, xs, us = closed_loop(ctrl, x0, s1_result.tf, s1_problem.vehicle, s1_problem.current)
    ref, _ = s1_result.sample(t)
    err = np.linalg.norm(xs[:, :3] - ref[:, :3], axis=1)
    assert err[t > 60.0].max() < 0.05  # converged halfway
    final = s1_problem.final_state()
    assert np.linalg.norm(xs[-1, :3] - final[:3]) <= 0.15
    assert abs(math.degrees(math.remainder(xs[-1, 3] - final[3], 2 * math.pi))) <= 2.0


def test_far_off_the_path_it_intercepts_without_orbiting(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    """Start 8 m to port, pointing 90 deg away from the plan: the LOS correction is clamped to the
    intercept angle, so the heading stays within it of the plan once turned, the vehicle joins
    the path and still arrives within the target tolerances."""
    ctrl = make_controller(s1_problem, dataclasses.replace(settings, actuator_lag_s=0.0))
    ctrl.set_reference_from_result(s1_result)
    x0 = s1_result.x[0].copy()
    psi = x0[3]
    x0[:3] += [8.0 * math.sin(psi), -8.0 * math.cos(psi), 0.0]
    x0[3] -= math.radians(90.0)
    t, xs, _ = closed_loop(ctrl, x0, s1_result.tf, s1_problem.vehicle, s1_problem.current)
    ref, _ = s1_result.sample(t)
    heading_off = np.degrees(np.abs(np.remainder(xs[:, 3] - ref[:, 3] + np.pi, 2 * np.pi) - np.pi))
    turned = np.argmax(heading_off < settings.los_max_intercept_deg)
    assert turned > 0 and heading_off[turned:].max() < settings.los_max_intercept_deg + 10.0
    assert np.abs(np.diff(np.unwrap(xs[:, 3]))).max() < math.radians(15.0) / settings.rate_hz * 1.5
    final = s1_problem.final_state()
    assert np.linalg.norm(xs[-1, :3] - final[:3]) <= 0.15
    assert abs(math.degrees(math.remainder(xs[-1, 3] - final[3], 2 * math.pi))) <= 2.0


def test_terminal_blend_arrives_on_the_reference_heading_and_surge(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    """Mid-plan a lateral offset turns the vehicle back (LOS) and lagging the schedule speeds it
    up; over the last terminal_blend_m both shares fall to their terminal weights (0), so at the
    end the same offsets leave the yaw and surge commands alone: it arrives on the planned heading
    and surge rather than on the planned position and time."""
    assert settings.terminal_los_weight == 0.0 and settings.terminal_schedule_weight == 0.0
    assert settings.terminal_blend_m > 0.0
    effects = {}
    for where in ("middle", "end"):
        for axis, name in ((2, "lateral"), (0, "behind")):
            out = []
            for offset in (0.0, 0.3):
                ctrl = make_controller(s1_problem, settings)
                ctrl.set_reference_from_result(s1_result)
                path = ctrl.reference
                assert path is not None
                k = path.plan_end_index // 2 if where == "middle" else path.plan_end_index
                state = path.states[k].copy()
                psi = state[3]
                if name == "lateral":
                    state[:3] += offset * np.array([math.sin(psi), -math.cos(psi), 0.0])
                    tau = k * path.step_s
                else:  # on the path, `offset` s late
                    tau = k * path.step_s + offset
                out.append(ctrl.command(tau, state).thrust[axis])
            effects[(where, name)] = abs(out[1] - out[0])
    assert effects[("middle", "lateral")] > 0.1 and effects[("middle", "behind")] > 0.1, effects
    assert effects[("end", "lateral")] < 1e-9 and effects[("end", "behind")] < 1e-9, effects


def test_integral_action_removes_a_constant_disturbance(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    """Unmodelled constant forces (extra surge drag 2 N, net buoyancy 7 N, a 0.5 N m yaw bias):
    the boundary layer alone leaves a steady error phi d / (M k) / lambda (cm); the integral of the
    sliding surface removes it by arrival."""
    disturbance = np.array([-2.0, -7.0, 0.5])
    finals = []
    for kappa in (0.0, settings.heave_integral_1_s2):
        s = dataclasses.replace(
            settings,
            surge_integral_1_s2=kappa,
            heave_integral_1_s2=kappa,
            yaw_integral_1_s2=kappa,
            actuator_lag_s=0.0,
        )
        ctrl = make_controller(s1_problem, s)
        ctrl.set_reference_from_result(s1_result)
        t, xs, _ = closed_loop(
            ctrl,
            s1_result.x[0],
            s1_result.tf,
            s1_problem.vehicle,
            s1_problem.current,
            disturbance=disturbance,
        )
        finals.append(float(np.linalg.norm(xs[-1, :3] - s1_result.x[-1, :3])))
    assert settings.heave_integral_1_s2 > 0.0
    assert finals[0] > 0.02 and finals[1] < 1e-3, finals


def test_no_integral_windup_while_saturated(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    """10 s held 5 m below the path (heave saturated, far outside the boundary layer), then back on the
    plan: conditional integration leaves no residue, the command is the plan's again."""
    ctrl = make_controller(s1_problem, dataclasses.replace(settings, thrust_limit_fraction=0.25))
    ctrl.set_reference_from_result(s1_result)
    path = ctrl.reference
    assert path is not None and settings.heave_integral_1_s2 > 0.0
    limit = 0.25 * 2.0 * s1_problem.thrust_limits[1]
    for k in range(200):
        state = path.states[k].copy()
        tangent = path.positions[k + 1] - path.positions[k - 1 if k else 0]
        tangent /= np.linalg.norm(tangent)
        normal = np.array([0.0, 0.0, 1.0]) - tangent[2] * tangent  # keeps the closest point at k
        state[:3] += 5.0 * normal / np.linalg.norm(normal)
        assert abs(ctrl.command(k * path.step_s, state).thrust[1]) == pytest.approx(limit)
    k = 200
    lead = settings.actuator_lag_s + 0.5 / settings.rate_hz
    thrust = ctrl.command(k * path.step_s, path.states[k]).thrust
    assert thrust[1] == pytest.approx(path.thrust_at_time(k * path.step_s + lead)[1], abs=1e-9)


def test_replanning_is_bumpless(
    s1_problem: DockingProblem,
    s1_result: TrajectoryResult,
    settings: ControllerSettings,
    idvd: IdvdGenerator,
) -> None:
    """Fig. 5.29: halfway, replan from the current state and command (warm IDVD re-solve) and fly
    the new plan from t0 = now, under a constant unmodelled force. The integrators carry over, so
    the vehicle stays on the new plan (measured 0.2 mm; with them reset it was 35 mm)."""
    disturbance = np.array([-2.0, -7.0, 0.5])
    ctrl = make_controller(s1_problem, dataclasses.replace(settings, actuator_lag_s=0.0))
    ctrl.set_reference_from_result(s1_result)
    half = 0.5 * s1_result.tf
    t, xs, us = closed_loop(
        ctrl, s1_result.x[0], half, s1_problem.vehicle, s1_problem.current, disturbance=disturbance
    )
    replan = idvd.solve(
        s1_problem.with_start(xs[-1], us[-1], arrival_time_s=s1_result.tf - half),
        warm_start=s1_result,
    )
    assert replan.success
    ctrl.set_reference_from_result(replan, t0=half)
    t2, xs2, _ = closed_loop(
        ctrl,
        xs[-1],
        s1_result.tf - half,
        s1_problem.vehicle,
        s1_problem.current,
        disturbance=disturbance,
        t_start=half,
    )
    ref, _ = replan.sample(t2 - half)
    error = np.linalg.norm(xs2[:, :3] - ref[:, :3], axis=1)
    assert error.max() < 0.005, f"{error.max():.4f} m"


def test_non_finite_state_is_rejected(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    ctrl = make_controller(s1_problem, settings)
    ctrl.set_reference_from_result(s1_result)
    state = s1_result.x[0].copy()
    state[5] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        ctrl.command(0.0, state)
    fresh = make_controller(s1_problem, settings)  # nothing was corrupted
    fresh.set_reference_from_result(s1_result)
    np.testing.assert_array_equal(
        ctrl.command(0.0, s1_result.x[0]).thrust, fresh.command(0.0, s1_result.x[0]).thrust
    )


# -------------------------------------------------------------------------------------------------
# Without a plan
# -------------------------------------------------------------------------------------------------


def test_without_reference_zero_mode_commands_zero(
    s1_problem: DockingProblem, s1_result: TrajectoryResult, settings: ControllerSettings
) -> None:
    ctrl = make_controller(s1_problem, dataclasses.replace(settings, safe_command="zero"))
    assert not ctrl.has_reference
    np.testing.assert_array_equal(ctrl.command(0.0, s1_result.x[3]).thrust, np.zeros(3))
    ctrl.set_reference_from_result(s1_result)
    assert ctrl.has_reference
    ctrl.reset()
    assert not ctrl.has_reference
    np.testing.assert_array_equal(ctrl.command(1.0, s1_result.x[3]).thrust, np.zeros(3))


def test_station_keeping_holds_position_in_the_current(
    s1_problem: DockingProblem, settings: ControllerSettings
) -> None:
    ctrl = make_controller(
        s1_problem, dataclasses.replace(settings, safe_command="station_keeping")
    )
    x0 = np.array([10.0, 20.0, 5.0, math.radians(10.0), 0.3, 0.0, 0.0])
    t, xs, _ = closed_loop(ctrl, x0, 120.0, s1_problem.vehicle, s1_problem.current)
    late = t > 60.0  # it first turns round into the current
    drift = np.linalg.norm(xs[late, :3] - x0[:3], axis=1)
    assert drift.max() < 0.1, f"drift {drift.max():.2f} m"
    assert np.abs(xs[late, 2] - x0[2]).max() < 0.05
    heading_into_current = math.atan2(-s1_problem.current.east, -s1_problem.current.north)
    assert abs(math.remainder(xs[-1, 3] - heading_into_current, 2 * math.pi)) < math.radians(2.0)
