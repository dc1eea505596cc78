"""Monte Carlo trial draws (thesis 4.8, 5.5; docs/design.md §7 MC1-MC3).

The ranges come from ``config/campaigns/mc.yaml`` (:class:`CampaignConfig`, read with the project's
one validating loader). Each trial ``i`` of a campaign with seed ``K`` draws its values from
``SeedSequence(K, spawn_key=(crc32(test), i))`` -- the ``i``-th child that ``SeedSequence(K)`` would
spawn, in a stream of its own per test -- so a trial's draw depends on (seed, test, index) only,
never on the worker count, the order of execution or the other trials. Samples are uniform,
(4-57)/(4-58): pose offsets ``U(-h, +h)`` around the nominal pose, currents ``U(low, high)``.
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from auv_dock_guidance.core.config import (
    ANGLE_DEG,
    DISTANCE_M,
    SPEED_M_S,
    ConfigError,
    Scenario,
    default_config_dir,
    load_settings,
)

__all__ = [
    "ONLINE_TESTS",
    "TESTS",
    "CampaignConfig",
    "CurrentRange",
    "Interval",
    "PerturbationSpec",
    "PoseSpread",
    "TrialDraw",
    "apply_draw",
    "campaign_config_path",
    "draw_trial",
    "load_campaign_config",
    "trial_seed_sequence",
]

#: The campaign tests of thesis 4.8 / 5.5, in order, and the online docking test (docs/design.md
#: §13: the whole online loop with its USBL, judged against the true station).
TESTS: tuple[str, ...] = ("mc1", "mc2", "mc3", "online")
#: Tests whose trials fly the online loop (auv_dock_sim.core.online) rather than one plan.
ONLINE_TESTS: tuple[str, ...] = ("online",)


@dataclass(frozen=True)
class PoseSpread:
    """Half-widths h of a uniform pose perturbation ``U(-h, +h)`` (m, m, m, deg in the file)."""

    north_m: float = field(default=0.0, metadata=DISTANCE_M())
    east_m: float = field(default=0.0, metadata=DISTANCE_M())
    depth_m: float = field(default=0.0, metadata=DISTANCE_M())
    heading_deg: float = field(default=0.0, metadata=ANGLE_DEG("nonneg", max=180.0))


@dataclass(frozen=True)
class Interval:
    """A closed interval ``[low, high]`` sampled uniformly (``low == high`` fixes the value); a
    current component (m/s), the only thing sampled from intervals."""

    low: float = field(metadata=SPEED_M_S())
    high: float = field(metadata=SPEED_M_S())


@dataclass(frozen=True)
class CurrentRange:
    """Ranges of the constant current's north (cx) and east (cy) components (m/s)."""

    north: Interval
    east: Interval


@dataclass(frozen=True)
class PerturbationSpec:
    """What one test perturbs; a missing part keeps the scenario's nominal value. ``scenario``:
    the test's own nominal mission (default: the campaign's)."""

    description: str = ""
    scenario: str | None = None
    start: PoseSpread | None = None
    dock: PoseSpread | None = None
    current_m_s: CurrentRange | None = None


@dataclass(frozen=True)
class CampaignConfig:
    """``config/campaigns/mc.yaml``, section ``campaign``: defaults and the three tests' ranges.

    ``uncertainty``: every trial scales the simulator's hydrodynamic coefficients by
    ``U(1 - uncertainty, 1 + uncertainty)`` (thesis 4.8.1: 10 %); the planner keeps the nominal
    model.
    """

    mc1: PerturbationSpec
    mc2: PerturbationSpec
    mc3: PerturbationSpec
    online: PerturbationSpec
    scenario: str = "s1"
    trials: int = field(default=200, metadata={"min": 1})
    uncertainty: float = field(default=0.1, metadata={"min": 0.0, "lt": 1.0})

    def test(self, name: str) -> PerturbationSpec:
        """The spec of test ``name`` (one of :data:`TESTS`)."""
        if name not in TESTS:
            raise ValueError(f"unknown test {name!r}; known: {', '.join(TESTS)}")
        spec: PerturbationSpec = getattr(self, name)
        return spec

    def scenario_of(self, name: str) -> str:
        """The nominal scenario of test ``name``: its own, else the campaign's."""
        return self.test(name).scenario or self.scenario


def campaign_config_path(config_dir: Path | None = None) -> Path:
    """``<config_dir>/campaigns/mc.yaml``."""
    root = config_dir if config_dir is not None else default_config_dir()
    return root / "campaigns" / "mc.yaml"


def load_campaign_config(
    path: Path | None = None, config_dir: Path | None = None
) -> CampaignConfig:
    """Read and validate a campaign file (default ``<config_dir>/campaigns/mc.yaml``).

    Raises
    ------
    ConfigError
        Naming the file and key: the generic checks of ``from_mapping`` plus ``low <= high``.
    """
    path = Path(path) if path is not None else campaign_config_path(config_dir)
    config = load_settings(CampaignConfig, path, "campaign")
    for name in TESTS:
        current = config.test(name).current_m_s
        if current is None:
            continue
        for axis in ("north", "east"):
            iv: Interval = getattr(current, axis)
            if iv.low > iv.high:
                raise ConfigError(
                    path,
                    f"campaign.{name}.current_m_s.{axis}",
                    f"low ({iv.low}) must be <= high ({iv.high})",
                )
    return config


@dataclass(frozen=True)
class TrialDraw:
    """The random values of one trial (SI units, radians).

    ``start_offset`` / ``dock_offset``: (north m, east m, depth m, heading rad) added to the
    nominal pose (zeros when the test does not perturb it); ``current``: (cx, cy) m/s replacing
    the scenario's current, or None; ``sim_seed``: seed of the SITL run (navigation noise and the
    hydrodynamic draw of ``uncertainty``).
    """

    test: str
    index: int
    start_offset: tuple[float, float, float, float]
    dock_offset: tuple[float, float, float, float]
    current: tuple[float, float] | None
    uncertainty: float
    sim_seed: int

    def as_dict(self) -> dict[str, Any]:
        """JSON form (degrees in ``*_deg`` keys)."""
        out: dict[str, Any] = {}
        for prefix, off in (("start", self.start_offset), ("dock", self.dock_offset)):
            out[f"{prefix}_north_m"], out[f"{prefix}_east_m"], out[f"{prefix}_depth_m"] = off[:3]
            out[f"{prefix}_heading_deg"] = math.degrees(off[3])
        out["current_north_m_s"], out["current_east_m_s"] = self.current or (None, None)
        out["uncertainty"] = self.uncertainty
        out["sim_seed"] = self.sim_seed
        return out


def trial_seed_sequence(seed: int, test: str, index: int) -> np.random.SeedSequence:
    """The SeedSequence of trial ``index`` of ``test`` in a campaign seeded ``seed``."""
    return np.random.SeedSequence(int(seed), spawn_key=(zlib.crc32(test.encode()), int(index)))


def _pose_offset(
    rng: np.random.Generator, spread: PoseSpread | None
) -> tuple[float, float, float, float]:
    if spread is None:
        return (0.0, 0.0, 0.0, 0.0)
    h = np.array([spread.north_m, spread.east_m, spread.depth_m, math.radians(spread.heading_deg)])
    d = rng.uniform(-h, h)
    return (float(d[0]), float(d[1]), float(d[2]), float(d[3]))


def draw_trial(
    config: CampaignConfig, test: str, seed: int, index: int, uncertainty: float | None = None
) -> TrialDraw:
    """Draw trial ``index`` of ``test`` (module docstring: independent of any other trial).

    Parameters
    ----------
    config : the campaign ranges.
    test : one of :data:`TESTS`.
    seed : the campaign seed (>= 0).
    index : trial index (>= 0).
    uncertainty : overrides ``config.uncertainty``.
    """
    if seed < 0 or index < 0:
        raise ValueError(f"seed and index must be >= 0, got {seed}, {index}")
    spec = config.test(test)
    rng = np.random.default_rng(trial_seed_sequence(seed, test, index))
    start = _pose_offset(rng, spec.start)
    dock = _pose_offset(rng, spec.dock)
    current = None
    if spec.current_m_s is not None:
        c = spec.current_m_s
        current = (
            float(rng.uniform(c.north.low, c.north.high)),
            float(rng.uniform(c.east.low, c.east.high)),
        )
    sim_seed = int(rng.integers(0, 2**31 - 1))
    return TrialDraw(
        test=test,
        index=int(index),
        start_offset=start,
        dock_offset=dock,
        current=current,
        uncertainty=config.uncertainty if uncertainty is None else float(uncertainty),
        sim_seed=sim_seed,
    )


def apply_draw(scenario: Scenario, draw: TrialDraw) -> Scenario:
    """The scenario of one trial: nominal start/dock pose plus the offsets, current replaced. A
    moving (towed) station's velocity turns with its heading: it is towed along its axis.

    Raises
    ------
    ValueError
        If a perturbed depth is negative (above the surface).
    """
    s, d = scenario.start, scenario.dock
    so, do = draw.start_offset, draw.dock_offset
    start = dataclasses.replace(
        s,
        north_m=s.north_m + so[0],
        east_m=s.east_m + so[1],
        depth_m=s.depth_m + so[2],
        heading_rad=s.heading_rad + so[3],
    )
    dock = dataclasses.replace(
        d,
        north_m=d.north_m + do[0],
        east_m=d.east_m + do[1],
        depth_m=d.depth_m + do[2],
        heading_rad=d.heading_rad + do[3],
        velocity_ne_m_s=_turned(d.velocity_ne_m_s, do[3]),
    )
    if start.depth_m < 0.0 or dock.depth_m < 0.0:
        raise ValueError(
            f"trial {draw.index}: a perturbed depth is above the surface "
            f"(start {start.depth_m:.2f} m, dock {dock.depth_m:.2f} m)"
        )
    cx, cy = (
        draw.current
        if draw.current is not None
        else (scenario.current_north_m_s, scenario.current_east_m_s)
    )
    return dataclasses.replace(
        scenario, start=start, dock=dock, current_north_m_s=cx, current_east_m_s=cy
    )


def _turned(velocity: tuple[float, float] | None, angle_rad: float) -> tuple[float, float] | None:
    """A horizontal velocity (north, east) turned by ``angle_rad`` (about down, as headings)."""
    if velocity is None:
        return None
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return (c * velocity[0] - s * velocity[1], s * velocity[0] + c * velocity[1])
