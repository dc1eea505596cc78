"""Figure of a SITL run (thesis Figs 5.7-5.10 in one sheet): planned vs flown 3D path with the
no-fly spheres and the station, heading and yaw rate, surge and heave, planned vs commanded thrusts."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from auv_dock_guidance.core.config import Scenario  # noqa: E402
from auv_dock_guidance.core.evaluation import dense_samples  # noqa: E402
from auv_dock_guidance.plots import draw_scene  # noqa: E402

from .core.sitl import SitlResult  # noqa: E402


def plot_sitl(result: SitlResult, scenario: Scenario, path: Path) -> Path:
    """Write a PNG of ``result`` (planned: solid blue; flown: dashed black, as in the thesis).
    Returns ``path``."""
    plan, h = result.plan, result.histories
    tp, xp, up = dense_samples(plan, 1201)
    t, st, cmd = h["t"], h["state"], h["command"]
    fig = plt.figure(figsize=(14, 8.5), constrained_layout=True)
    grid = fig.add_gridspec(3, 2, width_ratios=(1.25, 1.0))
    ax3 = fig.add_subplot(grid[:, 0], projection="3d")
    ax3.plot(xp[:, 0], xp[:, 1], xp[:, 2], color="tab:blue", label=f"{plan.method} plan")
    ax3.plot(st[:, 0], st[:, 1], st[:, 2], color="black", linestyle="--", label="SITL")
    draw_scene(
        ax3,
        xp[0, :3],
        scenario.dock.position,
        scenario.dock.arrival_heading_rad,
        scenario.no_fly_zones,
    )

    ax = fig.add_subplot(grid[0, 1])
    ax.plot(tp, np.degrees(xp[:, 3]), color="tab:blue", label="heading plan (deg)")
    ax.plot(t, np.degrees(np.unwrap(st[:, 5])), color="black", linestyle="--", label="heading SITL")
    ax.plot(tp, np.degrees(xp[:, 6]), color="tab:orange", label="yaw rate plan (deg/s)")
    ax.plot(t, np.degrees(st[:, 11]), color="tab:red", linestyle="--", label="yaw rate SITL")
    ax.set_ylabel("heading, yaw rate")
    ax.legend(fontsize="small")
    ax = fig.add_subplot(grid[1, 1])
    ax.plot(tp, xp[:, 4], color="tab:blue", label="surge plan (m/s)")
    ax.plot(t, st[:, 6], color="black", linestyle="--", label="surge SITL")
    ax.plot(tp, xp[:, 5], color="tab:orange", label="heave plan (m/s)")
    ax.plot(t, st[:, 8], color="tab:red", linestyle="--", label="heave SITL")
    ax.set_ylabel("velocity (m/s)")
    ax.legend(fontsize="small")
    ax = fig.add_subplot(grid[2, 1])
    for k, (name, colour) in enumerate(
        (("Tu (N)", "tab:blue"), ("Tw (N)", "tab:orange"), ("Tr (N m)", "tab:green"))
    ):
        ax.plot(tp, up[:, k], color=colour, label=f"{name} plan")
        ax.plot(
            t[:-1], cmd[:, k], color=colour, linestyle="--", linewidth=0.8, label=f"{name} SITL"
        )
    ax.set_ylabel("thrust")
    ax.set_xlabel("time (s)")
    ax.legend(fontsize="small", ncol=2)
    e = result.errors
    verdict = "docked" if result.docked else "NOT docked"
    detail = (
        f"dη = {e.position_m:.3f} m, dψ = {np.degrees(e.heading_rad):.2f} deg"
        if e is not None
        else result.message
    )
    fig.suptitle(f"{result.scenario}: {plan.method} in the SITL, {verdict} ({detail})")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
