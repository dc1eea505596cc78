"""Figures of planned trajectories (thesis Figs 5.1-5.4 in one sheet)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.axes3d import Axes3D  # noqa: E402

from auv_dock_guidance.core.config import NoFlyZone  # noqa: E402
from auv_dock_guidance.core.evaluation import dense_samples  # noqa: E402
from auv_dock_guidance.core.problem import DockingProblem  # noqa: E402
from auv_dock_guidance.core.result import TrajectoryResult  # noqa: E402


def _sphere(ax: Axes3D, center: np.ndarray, radius: float) -> None:
    a, b = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
    ax.plot_surface(
        center[0] + radius * np.cos(a) * np.sin(b),
        center[1] + radius * np.sin(a) * np.sin(b),
        center[2] + radius * np.cos(b),
        color="tab:red",
        alpha=0.35,
        linewidth=0,
    )


def ned_axes(ax: Axes3D) -> None:
    """Label a 3D axes north, east, depth, with depth increasing downwards."""
    ax.set_xlabel("north (m)")
    ax.set_ylabel("east (m)")
    ax.set_zlabel("depth (m)")
    ax.invert_zaxis()


def draw_scene(
    ax: Axes3D,
    start: np.ndarray,
    dock: np.ndarray,
    arrival_heading_rad: float,
    zones: Sequence[NoFlyZone],
) -> None:
    """The start, the station with 8 m of its funnel axis, the no-fly spheres, NED labels and
    the legend on a 3D axes that already holds the paths."""
    ax.scatter(*start, color="tab:green", marker="o", s=40, label="start")
    ax.scatter(*dock, color="black", marker="^", s=60, label="docking station")
    axis = np.array([np.cos(arrival_heading_rad), np.sin(arrival_heading_rad), 0.0])
    ax.plot(
        *np.stack([dock - 8.0 * axis, dock]).T, color="black", linestyle=":", label="funnel axis"
    )
    for zone in zones:
        _sphere(ax, zone.center, zone.radius_m)
    ned_axes(ax)
    ax.legend(loc="upper left")


def plot_plan(
    problem: DockingProblem, result: TrajectoryResult, path: Path, title: str = ""
) -> Path:
    """Write a PNG: 3D path with no-fly spheres and the station, heading and yaw rate, surge and
    heave, thrusts against their bounds. Returns ``path``."""
    t, x, u = dense_samples(result, 1201)
    fig = plt.figure(figsize=(14, 8.5), constrained_layout=True)
    grid = fig.add_gridspec(3, 2, width_ratios=(1.25, 1.0))
    ax3 = fig.add_subplot(grid[:, 0], projection="3d")
    ax3.plot(x[:, 0], x[:, 1], x[:, 2], color="tab:blue", label=f"{result.method} path")
    draw_scene(
        ax3,
        problem.start[:3],
        problem.dock_position,
        problem.arrival_heading_rad,
        problem.no_fly_zones,
    )

    ax = fig.add_subplot(grid[0, 1])
    ax.plot(t, np.degrees(x[:, 3]), label="heading (deg)")
    ax.plot(t, np.degrees(x[:, 6]), label="yaw rate (deg/s)")
    r_max = np.degrees(problem.limits.yaw_rate_rad_s)
    ax.axhline(r_max, color="grey", linestyle="--", linewidth=0.8)
    ax.axhline(-r_max, color="grey", linestyle="--", linewidth=0.8)
    ax.set_ylabel("heading, yaw rate")
    ax.legend()
    ax = fig.add_subplot(grid[1, 1])
    ax.plot(t, x[:, 4], label="surge u (m/s)")
    ax.plot(t, x[:, 5], label="heave w (m/s)")
    ax.set_ylabel("velocity (m/s)")
    ax.legend()
    ax = fig.add_subplot(grid[2, 1])
    for k, name in enumerate(("Tu (N)", "Tw (N)", "Tr (N m)")):
        (line,) = ax.plot(t, u[:, k], label=name)
        bound = problem.thrust_limits[k]
        ax.axhline(bound, color=line.get_color(), linestyle="--", linewidth=0.8)
        ax.axhline(-bound, color=line.get_color(), linestyle="--", linewidth=0.8)
    ax.set_ylabel("thrust")
    ax.set_xlabel("time (s)")
    ax.legend()
    fig.suptitle(title or f"{problem.name}: {result.method}, J = {result.cost:.4f}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


_COSTATE_NAMES = ("x", "y", "z", "psi", "u", "w", "r", "Tu", "Tw", "Tr")


def plot_costates(
    problem: DockingProblem, result: TrajectoryResult, path: Path, title: str = ""
) -> Path:
    """Write a PNG of a pseudospectral result's costates (from the NLP multipliers) and its
    Hamiltonian, as thesis Figs 4.16-4.18 (4.37-4.39 for the 10-state form). Returns ``path``.

    Raises KeyError if ``result`` carries no post-optimality report (non-PS generators).
    """
    report = result.diagnostics["optimality"]
    t, lam, ham = report.t, report.costates, report.hamiltonian
    groups = [
        ("spatial costates (3-38)", (0, 1, 2)),
        ("heading, yaw-rate costates", (3, 6)),
        ("surge, heave costates", (4, 5)),
    ]
    if lam.shape[1] == 10:
        groups.append(("thrust costates (4-19)", (7, 8, 9)))
    fig, axes = plt.subplots(
        len(groups) + 1,
        1,
        figsize=(9, 2.4 * (len(groups) + 1)),
        sharex=True,
        constrained_layout=True,
    )
    for ax, (label, idx) in zip(axes, groups):
        for k in idx:
            ax.plot(t, lam[:, k], marker=".", markersize=3, label=f"lambda_{_COSTATE_NAMES[k]}")
        ax.set_ylabel(label)
        ax.legend(loc="best", fontsize=8)
    ax = axes[-1]
    ax.plot(t, ham, marker=".", markersize=3, color="black", label="H")
    if report.hamiltonian_target is not None:
        ax.axhline(
            report.hamiltonian_target,
            color="grey",
            linestyle="--",
            linewidth=0.8,
            label="target (3-51)",
        )
    checks = ", ".join(
        f"{name} {c.deviation:.1e} {'ok' if c.passed else 'FAIL'}"
        for name, c in report.checks.items()
    )
    ax.set_ylabel("Hamiltonian")
    ax.set_xlabel("time (s)")
    ax.legend(loc="best", fontsize=8)
    fig.suptitle(
        title or f"{problem.name}: {result.method} costates and Hamiltonian\n{checks}", fontsize=9
    )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
