"""Figures of a recorded online run (thesis Figs 5.30-5.37): every received plan and the flown path
in 3D with the no-fly spheres (and a moving station's track), heading and yaw rate, surge and
heave velocities, planned and commanded thrusts. Input is a
:class:`auv_dock_sim.recording.RecordedRun` (NED / FRD, seconds)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from auv_dock_guidance.plots import _sphere, ned_axes  # noqa: E402

from .recording import RecordedRun  # noqa: E402

#: File names written by :func:`plot_run`, in order.
FIGURES = ("paths_3d.png", "yaw.png", "velocities.png", "thrusts.png")


def _time_origin(run: RecordedRun) -> float:
    starts = [p.t[0] for p in run.plans] + list(run.flown_t[:1]) + list(run.thrust_t[:1])
    return float(min(starts)) if starts else 0.0


def _plan_label(run: RecordedRun, k: int) -> str:
    plan = run.plans[k]
    return f"plan {plan.plan_id} ({plan.method})"


def _series(
    run: RecordedRun,
    path: Path,
    t0: float,
    columns: list[tuple[int, str, str, float]],
    title: str,
    controls: bool = False,
) -> Path:
    """One figure of state (or control) columns: each plan solid, the flown/commanded dashed."""
    fig, axes = plt.subplots(
        len(columns),
        1,
        figsize=(10, 2.6 * len(columns)),
        sharex=True,
        constrained_layout=True,
        squeeze=False,
    )
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (col, name, unit, scale) in zip(axes[:, 0], columns):
        for k, plan in enumerate(run.plans):
            values = (plan.controls if controls else plan.states)[:, col]
            ax.plot(
                plan.t - t0,
                scale * values,
                color=colours[k % len(colours)],
                label=_plan_label(run, k),
            )
        t, data = (run.thrust_t, run.thrust) if controls else (run.flown_t, run.flown_states)
        if len(t):
            values = data[:, col]
            if not controls and col == 3:
                values = np.unwrap(values)
            ax.plot(
                t - t0,
                scale * values,
                color="black",
                linestyle="--",
                linewidth=0.9,
                label="commanded"
                if controls
                else f"flown ({run.flown_topic}" + (", over ground)" if col in (4, 5) else ")"),
            )
        ax.set_ylabel(f"{name} ({unit})")
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small")
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _paths_3d(run: RecordedRun, path: Path, station: StationTrack | None) -> Path:
    fig = plt.figure(figsize=(10, 8), constrained_layout=True)
    ax = fig.add_subplot(projection="3d")
    for k, plan in enumerate(run.plans):
        x = plan.states
        ax.plot(x[:, 0], x[:, 1], x[:, 2], label=_plan_label(run, k))
    if station is not None and len(run.flown_t):
        # a moving station: its true track over the mission, and where each plan meets it
        t = np.array([run.flown_t[0], run.flown_t[-1]]) - station.t0_s
        track = station.start[None, :] + t[:, None] * station.velocity[None, :]
        ax.plot(*track.T, color="tab:red", linewidth=2.0, label="station track (true)")
        ends = np.array([plan.states[-1, :3] for plan in run.plans]).reshape(-1, 3)
        ax.scatter(*ends.T, color="tab:red", marker="x", s=30, label="planned intercepts")
    if len(run.flown_states):
        x = run.flown_states
        ax.plot(
            x[:, 0],
            x[:, 1],
            x[:, 2],
            color="black",
            linestyle="--",
            label=f"flown ({run.flown_topic})",
        )
        ax.scatter(*x[0, :3], color="tab:green", marker="o", s=40, label="start")
    if len(run.dock_estimates):
        d = run.dock_estimates
        ax.scatter(
            d[:, 0], d[:, 1], d[:, 2], color="black", marker="^", s=40, label="station estimates"
        )
    for center, radius in run.no_fly_zones:
        _sphere(ax, center, radius)
    ned_axes(ax)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", fontsize="small")
    ax.set_title(f"{len(run.plans)} plans and the flown path, {len(run.no_fly_zones)} no-fly zones")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


@dataclass(frozen=True)
class StationTrack:
    """A moving station's true track: at ``start`` (3,) (m, NED) at ROS time ``t0_s``, moving at
    ``velocity`` (3,) (m/s)."""

    start: NDArray[np.float64]
    velocity: NDArray[np.float64]
    t0_s: float = 0.0


def plot_run(run: RecordedRun, out_dir: Path, station: StationTrack | None = None) -> list[Path]:
    """Write :data:`FIGURES` of ``run`` into ``out_dir`` (created); returns their paths.
    Plans are solid lines (one colour each); the flown path and the commanded thrusts dashed;
    a moving ``station``'s track and each plan's intercept of it in red."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = _time_origin(run)
    deg = float(np.degrees(1.0))
    names = iter(FIGURES)
    return [
        _paths_3d(run, out_dir / next(names), station),
        _series(
            run,
            out_dir / next(names),
            t0,
            [(3, "heading", "deg", deg), (6, "yaw rate", "deg/s", deg)],
            "Heading and yaw rate: plans vs flown",
        ),
        _series(
            run,
            out_dir / next(names),
            t0,
            [(4, "surge u", "m/s", 1.0), (5, "heave w", "m/s", 1.0)],
            "Surge and heave velocities: plans vs flown",
        ),
        _series(
            run,
            out_dir / next(names),
            t0,
            [(0, "Tu", "N", 1.0), (1, "Tw", "N", 1.0), (2, "Tr", "N m", 1.0)],
            "Thrusts: planned vs commanded",
            controls=True,
        ),
    ]
