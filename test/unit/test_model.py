"""Tests of auv_dock_guidance.core.model against independent truths: the equations of docs/design.md §2
written out by hand, numpy/CasADi agreement, equilibria, kinematics and dissipation of the damping."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_dock_guidance.core.config import VehicleParams, load_vehicle
from auv_dock_guidance.core.model import (
    Current,
    equilibrium_thrust,
    hydrodynamic_forces,
    reduced_dynamics,
    ten_state_dynamics,
    wrap_angle,
)

CURRENT = Current(0.25, -0.15)


@pytest.fixture(scope="module")
def vehicle() -> VehicleParams:
    return load_vehicle("flinders_auv")


def _random_states(rng: np.random.Generator, k: int) -> tuple[np.ndarray, np.ndarray]:
    """States with velocities of both signs (exercising |.|) and thrusts, shapes (7, k), (3, k)."""
    x = np.vstack(
        [
            rng.uniform(-100.0, 100.0, (3, k)),
            rng.uniform(-2.0 * np.pi, 2.0 * np.pi, (1, k)),
            rng.uniform(-1.5, 1.5, (1, k)),
            rng.uniform(-0.5, 0.5, (1, k)),
            rng.uniform(-0.4, 0.4, (1, k)),
        ]
    )
    u = rng.uniform(-20.0, 20.0, (3, k))
    return x, u


def _by_hand(x: np.ndarray, thrust: np.ndarray, v: VehicleParams, c: Current) -> np.ndarray:
    """(3-18)-(3-21) as written in docs/design.md §2, one state at a time."""
    _, _, _, psi, su, sw, sr = (float(a) for a in x)
    tu, tw, tr = (float(a) for a in thrust)
    return np.array(
        [
            su * np.cos(psi) + c.north,
            su * np.sin(psi) + c.east,
            sw,
            sr,
            (tu + (v.x_u + v.x_uu * abs(su)) * su) / v.mass_surge_kg,
            (tw + (v.z_w + v.z_ww * abs(sw)) * sw) / v.mass_heave_kg,
            (tr + (v.n_r + v.n_rr * abs(sr)) * sr) / v.inertia_yaw_kg_m2,
        ]
    )


def test_reduced_dynamics_matches_hand_written_equations(vehicle: VehicleParams) -> None:
    x, u = _random_states(np.random.default_rng(1), 25)
    for j in range(x.shape[1]):
        got = reduced_dynamics(x[:, j], u[:, j], vehicle, CURRENT)
        np.testing.assert_allclose(
            got, _by_hand(x[:, j], u[:, j], vehicle, CURRENT), rtol=1e-13, atol=1e-13
        )


@pytest.mark.parametrize("smooth_eps", [0.0, 1e-4])
def test_reduced_dynamics_numpy_and_casadi_agree(vehicle: VehicleParams, smooth_eps: float) -> None:
    xs, us = ca.SX.sym("x", 7), ca.SX.sym("u", 3)
    f = ca.Function("f", [xs, us], [reduced_dynamics(xs, us, vehicle, CURRENT, smooth_eps)])
    x, u = _random_states(np.random.default_rng(2), 40)
    for j in range(x.shape[1]):
        sym = np.asarray(f(x[:, j], u[:, j]), dtype=float).ravel()
        num = reduced_dynamics(x[:, j], u[:, j], vehicle, CURRENT, smooth_eps)
        np.testing.assert_allclose(sym, num, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("smooth_eps", [0.0, 1e-4])
def test_ten_state_dynamics_numpy_and_casadi_agree(
    vehicle: VehicleParams, smooth_eps: float
) -> None:
    xs, vs = ca.SX.sym("x", 10), ca.SX.sym("v", 3)
    f = ca.Function("f", [xs, vs], [ten_state_dynamics(xs, vs, vehicle, CURRENT, smooth_eps)])
    rng = np.random.default_rng(3)
    x7, thrust = _random_states(rng, 30)
    x = np.vstack([x7, thrust])
    v = rng.uniform(-0.5, 0.5, (3, 30))
    for j in range(x.shape[1]):
        sym = np.asarray(f(x[:, j], v[:, j]), dtype=float).ravel()
        num = ten_state_dynamics(x[:, j], v[:, j], vehicle, CURRENT, smooth_eps)
        np.testing.assert_allclose(sym, num, rtol=1e-12, atol=1e-12)
        # (4-16): the head is the 7-state model driven by the thrust states, the tail is v
        np.testing.assert_allclose(
            num[:7],
            reduced_dynamics(x[:7, j], x[7:, j], vehicle, CURRENT, smooth_eps),
            rtol=1e-14,
            atol=1e-14,
        )
        np.testing.assert_array_equal(num[7:], v[:, j])


def test_vectorised_call_equals_column_wise_calls(vehicle: VehicleParams) -> None:
    x, u = _random_states(np.random.default_rng(4), 17)
    batch = reduced_dynamics(x, u, vehicle, CURRENT)
    assert batch.shape == (7, 17)
    for j in range(17):
        np.testing.assert_allclose(
            batch[:, j], reduced_dynamics(x[:, j], u[:, j], vehicle, CURRENT), rtol=0, atol=0
        )
    v = np.random.default_rng(5).uniform(-1.0, 1.0, (3, 17))
    x10 = np.vstack([x, u])
    batch10 = ten_state_dynamics(x10, v, vehicle, CURRENT)
    assert batch10.shape == (10, 17)
    for j in range(17):
        np.testing.assert_allclose(
            batch10[:, j], ten_state_dynamics(x10[:, j], v[:, j], vehicle, CURRENT), rtol=0, atol=0
        )


def test_kinematics_in_a_current(vehicle: VehicleParams) -> None:
    """Heading east at 0.3 m/s through the water in a 0.25 m/s northward current."""
    x = np.array([0.0, 0.0, 3.0, np.pi / 2, 0.3, 0.1, 0.05])
    xdot = reduced_dynamics(x, np.zeros(3), vehicle, Current(0.25, 0.0))
    assert xdot[0] == pytest.approx(0.25, abs=1e-15)
    assert xdot[1] == pytest.approx(0.3, abs=1e-15)
    assert xdot[2] == pytest.approx(0.1, abs=1e-15)  # zdot = w
    assert xdot[3] == pytest.approx(0.05, abs=1e-15)  # psidot = r


@pytest.mark.parametrize(
    "velocities", [(0.4, 0.0, 0.0), (0.3, -0.2, 0.1), (-0.5, 0.3, -0.25), (1.2, 0.05, 0.26)]
)
def test_equilibrium_thrust_gives_zero_body_accelerations(
    vehicle: VehicleParams, velocities: tuple[float, float, float]
) -> None:
    su, sw, sr = velocities
    thrust = equilibrium_thrust(su, sw, sr, vehicle)
    x = np.array([10.0, -5.0, 4.0, 0.7, su, sw, sr])
    np.testing.assert_allclose(reduced_dynamics(x, thrust, vehicle, CURRENT)[4:], 0.0, atol=1e-14)
    # and the thrust opposes the drag: T = -(X + X|u| |u|) u > 0 for u > 0 (drag coefficients < 0)
    expected_tu = -(vehicle.x_u + vehicle.x_uu * abs(su)) * su
    assert thrust[0] == pytest.approx(expected_tu, rel=1e-14)
    assert np.all(np.sign(thrust) == np.sign(velocities))


def test_hydrodynamic_forces_are_odd_and_dissipative(vehicle: VehicleParams) -> None:
    vel = np.linspace(-1.0, 1.0, 41)
    fx, fz, fn = hydrodynamic_forces(vel, vel, vel, vehicle)
    mx, mz, mn = hydrodynamic_forces(-vel, -vel, -vel, vehicle)
    for f, m in ((fx, mx), (fz, mz), (fn, mn)):
        np.testing.assert_allclose(f, -m, rtol=0, atol=1e-15)
        assert np.all(f * vel <= 0.0)
        assert np.all(f[vel > 0] < 0.0)


def test_damping_dissipates_kinetic_energy(vehicle: VehicleParams) -> None:
    """With zero thrust, E = m_u u^2 + m_w w^2 + I r^2 strictly decreases (dE/dt = 2 v . D(v) v < 0)."""

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        return reduced_dynamics(x, np.zeros(3), vehicle, CURRENT)

    x0 = np.array([0.0, 0.0, 5.0, 0.3, 1.0, -0.5, 0.3])
    t = np.linspace(0.0, 60.0, 301)
    sol = solve_ivp(rhs, (0.0, 60.0), x0, t_eval=t, rtol=1e-10, atol=1e-12)
    assert sol.success
    u, w, r = sol.y[4], sol.y[5], sol.y[6]
    energy = (
        vehicle.mass_surge_kg * u**2
        + vehicle.mass_heave_kg * w**2
        + vehicle.inertia_yaw_kg_m2 * r**2
    )
    assert np.all(np.diff(energy) < 0.0)
    assert energy[-1] < 0.05 * energy[0]
    # velocities decay without changing sign (first-order damped axes)
    assert np.all(u > 0) and np.all(w < 0) and np.all(r > 0)


def test_smooth_abs_converges_to_exact_model(vehicle: VehicleParams) -> None:
    x, u = _random_states(np.random.default_rng(6), 50)
    x[4:, :5] = 0.0  # include zero velocities, where the smoothing differs most in relative terms
    exact = reduced_dynamics(x, u, vehicle, CURRENT)
    errors = []
    for eps in (1e-2, 1e-4, 1e-6, 1e-8, 1e-12):
        err = np.max(np.abs(reduced_dynamics(x, u, vehicle, CURRENT, smooth_eps=eps) - exact))
        # |sqrt(a^2 + eps) - |a|| <= sqrt(eps), times |coefficient * a| / inertia
        bound = np.sqrt(eps) * max(
            abs(vehicle.x_uu) * 1.5 / vehicle.mass_surge_kg,
            abs(vehicle.z_ww) * 0.5 / vehicle.mass_heave_kg,
            abs(vehicle.n_rr) * 0.4 / vehicle.inertia_yaw_kg_m2,
        )
        assert err <= bound * (1 + 1e-9)
        errors.append(err)
    assert all(b < a for a, b in zip(errors, errors[1:]))
    assert errors[-1] < 1e-5


def test_wrap_angle() -> None:
    a = np.array([0.0, np.pi, -np.pi, 3 * np.pi, 2 * np.pi + 0.1, -0.1, 7.0, -7.0])
    w = wrap_angle(a)
    assert np.all(w > -np.pi) and np.all(w <= np.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)
    assert w[1] == pytest.approx(np.pi) and w[2] == pytest.approx(np.pi)
    assert w[4] == pytest.approx(0.1)
