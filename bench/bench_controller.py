"""Controller benchmark: per-call time of ``DockingController.command`` and S1 tracking errors of the
traveling-waypoint SMC on the reduced model (3-18)-(3-21).

    .venv/bin/python bench/bench_controller.py [--repeat 5] [--scenario s1] [--sitl s1 s2 s3]

Cases on the reduced model (controller's rate, zero-order hold, fixed-step RK4 plant, actuators
limited to twice the planner's bounds as thesis 4.6.5; shipped gains):

perfect   the plant is the controller's model, start on the plan (the issue's test); the controller
          is told there is no thruster lag (``actuator_lag_s = 0``);
offset    perfect plant, start 2 m to port, 1 m shallow, 20 deg off, 0.1 m/s slow;
perturbed every mass and drag coefficient of the plant scaled by a seeded factor in [0.9, 1.1],
          first-order thrust lag (0.3 s), navigation noise (position 2 cm, heading 0.5 deg,
          velocities 1 cm/s and 0.2 deg/s; seeded), controller told a 0.3 s lag -- a stand-in for
          the 6-DoF SITL, not a substitute.

``--sitl``: also fly the IDVD plans of the named scenarios on the 6-DoF SITL of ``auv_dock_sim``
(its shipped settings: thruster lag, navigation noise, seed 0) and print its (3-52) errors.

Timing: median over the runs of the median per-call time of ``command`` inside the perfect-model
loop, and the wall time of that whole closed loop (plan excluded).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import time

import numpy as np

from auv_dock_guidance.core.config import VehicleParams, load_scenario
from auv_dock_guidance.core.control import ControllerSettings, DockingController
from auv_dock_guidance.core.generators import make_generator
from auv_dock_guidance.core.model import Current, reduced_dynamics
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.result import TrajectoryResult

LAG_S = 0.3
NOISE = np.array([0.02, 0.02, 0.02, math.radians(0.5), 0.01, 0.01, math.radians(0.2)])


def run(
    controller: DockingController,
    plan: TrajectoryResult,
    x0: np.ndarray,
    plant: VehicleParams,
    current: Current,
    lag_s: float = 0.0,
    noise: bool = False,
    seed: int = 0,
    substeps: int = 5,
) -> dict[str, float]:
    dt = 1.0 / controller.settings.rate_hz
    n = int(round(plan.tf / dt))
    h = dt / substeps
    rng = np.random.default_rng(seed)
    x = np.array(x0, dtype=float)
    thrust = np.zeros(3)
    calls = np.empty(n)
    xs = np.empty((n + 1, 7))
    xs[0] = x
    wall = time.perf_counter()
    for i in range(n):
        measured = x + rng.normal(scale=NOISE) if noise else x
        t0 = time.perf_counter()
        cmd = controller.command(i * dt, measured)
        calls[i] = time.perf_counter() - t0
        for _ in range(substeps):
            if lag_s > 0.0:  # exact first-order lag over one sub-step (thrust held piecewise)
                thrust = cmd.thrust + (thrust - cmd.thrust) * math.exp(-h / lag_s)
            else:
                thrust = cmd.thrust
            k1 = reduced_dynamics(x, thrust, plant, current)
            k2 = reduced_dynamics(x + 0.5 * h * k1, thrust, plant, current)
            k3 = reduced_dynamics(x + 0.5 * h * k2, thrust, plant, current)
            k4 = reduced_dynamics(x + h * k3, thrust, plant, current)
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        xs[i + 1] = x
    wall = time.perf_counter() - wall
    ref, _ = plan.sample(np.arange(n + 1) * dt)
    err = np.linalg.norm(xs[:, :3] - ref[:, :3], axis=1)
    final = plan.x[-1]
    return {
        "call_us": 1e6 * float(np.median(calls)),
        "loop_s": wall,
        "max_m": float(err.max()),
        "rms_m": float(np.sqrt(np.mean(err**2))),
        "pos_m": float(np.linalg.norm(xs[-1, :3] - final[:3])),
        "head_deg": abs(math.degrees(math.remainder(xs[-1, 3] - final[3], 2 * math.pi))),
        "du": abs(xs[-1, 4] - final[4]),
        "dw": abs(xs[-1, 5] - final[5]),
        "dr_deg_s": abs(math.degrees(xs[-1, 6] - final[6])),
    }


def perturbed(vehicle: VehicleParams, seed: int, spread: float = 0.1) -> VehicleParams:
    rng = np.random.default_rng(seed)
    names = [
        "mass_surge_kg",
        "mass_heave_kg",
        "inertia_yaw_kg_m2",
        "x_u",
        "x_uu",
        "z_w",
        "z_ww",
        "n_r",
        "n_rr",
    ]
    return dataclasses.replace(
        vehicle, **{k: getattr(vehicle, k) * (1.0 + rng.uniform(-spread, spread)) for k in names}
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--scenario", default="s1")
    parser.add_argument(
        "--sitl",
        nargs="*",
        default=[],
        metavar="SCENARIO",
        help="also fly these scenarios on the 6-DoF SITL",
    )
    args = parser.parse_args()
    problem = DockingProblem.from_scenario(load_scenario(args.scenario))
    plan = make_generator("idvd").solve(problem)
    shipped = ControllerSettings.load()
    settings = dataclasses.replace(shipped, actuator_lag_s=0.0)
    limits = 2.0 * problem.thrust_limits

    def controller() -> DockingController:
        c = DockingController(settings, problem.vehicle, limits, problem.current)
        c.set_reference_from_result(plan)
        return c

    x_off = plan.x[0].copy()
    psi = x_off[3]
    x_off[:3] += [2.0 * math.sin(psi), -2.0 * math.cos(psi), -1.0]
    x_off[3] += math.radians(20.0)
    x_off[4] -= 0.1

    perfect = [
        run(controller(), plan, plan.x[0], problem.vehicle, problem.current)
        for _ in range(args.repeat)
    ]
    rows = [
        ("perfect", perfect[-1]),
        ("offset", run(controller(), plan, x_off, problem.vehicle, problem.current)),
    ]
    timing_settings = settings
    settings = dataclasses.replace(shipped, actuator_lag_s=LAG_S)
    for seed in range(3):
        rows.append(
            (
                f"perturbed/{seed}",
                run(
                    controller(),
                    plan,
                    plan.x[0],
                    perturbed(problem.vehicle, seed),
                    problem.current,
                    lag_s=LAG_S,
                    noise=True,
                    seed=seed,
                ),
            )
        )
    n_calls = int(round(plan.tf * timing_settings.rate_hz))
    print(
        f"scenario {problem.name}: IDVD plan J = {plan.cost:.4f}, tf = {plan.tf:.1f} s, "
        f"{timing_settings.rate_hz:g} Hz -> {n_calls} commands per mission"
    )
    print(
        f"command: median {statistics.median(r['call_us'] for r in perfect):.1f} us per call "
        f"(median of {args.repeat} runs); closed loop incl. RK4 plant "
        f"{statistics.median(r['loop_s'] for r in perfect):.2f} s wall"
    )
    header = (
        f"{'case':13s} {'max err m':>10s} {'rms m':>8s} {'arr. pos m':>10s} "
        f"{'head deg':>8s} {'du m/s':>8s} {'dw m/s':>8s} {'dr deg/s':>8s}"
    )
    print(header)
    print("-" * len(header))
    for name, r in rows:
        print(
            f"{name:13s} {r['max_m']:10.2e} {r['rms_m']:8.1e} {r['pos_m']:10.2e} "
            f"{r['head_deg']:8.3f} {r['du']:8.4f} {r['dw']:8.4f} {r['dr_deg_s']:8.3f}"
        )
    if args.sitl:
        sitl(args.sitl)


def sitl(names: list[str]) -> None:
    """The 6-DoF SITL's own report for the shipped controller settings (imports auv_dock_sim)."""
    from auv_dock_sim.core.sitl import run_sitl

    generator = make_generator("idvd")
    print()
    header = (
        f"{'6-DoF SITL':13s} {'docked':>6s} {'pos m':>7s} {'head deg':>8s} {'du m/s':>8s} "
        f"{'dw m/s':>8s} {'dr deg/s':>8s} {'max xt m':>8s} {'J flown':>8s}  message"
    )
    print(header)
    print("-" * len(header))
    for name in names:
        r = run_sitl(load_scenario(name), "idvd", generator=generator)
        if r.errors is None or r.tracking is None:
            print(f"{name:13s} {str(r.docked):>6s}  {r.message}")
            continue
        e = r.errors.as_dict()
        print(
            f"{name:13s} {str(r.docked):>6s} {e['position_m']:7.3f} {e['heading_deg']:8.2f} "
            f"{e['surge_m_s']:8.4f} {e['heave_m_s']:8.4f} {e['yaw_rate_deg_s']:8.2f} "
            f"{r.tracking.max_cross_track_m:8.3f} {r.energy_J_actual:8.4f}  {r.message}"
        )


if __name__ == "__main__":
    main()
