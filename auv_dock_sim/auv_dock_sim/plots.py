"""The scene helpers of the plan figures, for the simulator's figures that draw the same scene:
they live in ``auv_dock_guidance.plots`` (with ``auv-dock plan``'s figures)."""

from __future__ import annotations

from auv_dock_guidance.plots import _sphere, draw_scene, ned_axes

__all__ = ["_sphere", "draw_scene", "ned_axes"]
