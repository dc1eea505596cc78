"""Tests of auv_dock_guidance.core.config: shipped files, conversions and every kind of bad input."""

from __future__ import annotations

import copy
import dataclasses
import inspect
import math
import typing
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pytest
import yaml

from auv_dock_guidance.core import config as cfg
from auv_dock_guidance.core.config import (
    ConfigError,
    from_mapping,
    load_scenario,
    load_settings,
    load_station,
    load_vehicle,
)
from auv_dock_sim.core import sim_params
from auv_dock_sim.core.sim_params import load_sim_vehicle

CONFIG_DIR = cfg.default_config_dir()
S1_FILE = CONFIG_DIR / "scenarios" / "s1.yaml"
VEHICLE_FILE = CONFIG_DIR / "vehicles" / "flinders_auv.yaml"
STATION_FILE = CONFIG_DIR / "stations" / "funnel_default.yaml"


def _raw(path: Path) -> dict[str, Any]:
    data = cfg.read_yaml(path)
    assert isinstance(data, dict)
    return data


def _write(tmp_path: Path, data: Any, name: str = "bad.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _assert_error(
    err: pytest.ExceptionInfo[ConfigError], path: Path, key: str, *words: str
) -> None:
    message = str(err.value)
    assert "\n" not in message
    assert path.name in message, message
    assert err.value.source is not None and err.value.source.name == path.name
    assert err.value.key == key, message
    assert f": {key}: " in message, message
    for word in words:
        assert word in message, message


# --------------------------------------------------------------------------------------------------
# Shipped files
# --------------------------------------------------------------------------------------------------


def test_scenario_names_lists_shipped_scenarios() -> None:
    assert {"s1", "s2", "s3", "s4"} <= set(cfg.scenario_names())
    assert cfg.scenario_names() == sorted(cfg.scenario_names())


@pytest.mark.parametrize("name", ["s1", "s2", "s3", "s4"])
def test_every_shipped_scenario_loads(name: str) -> None:
    scenario = load_scenario(name)
    assert scenario.name == name
    assert scenario.description
    assert scenario.source == CONFIG_DIR / "scenarios" / f"{name}.yaml"
    assert scenario.vehicle.name == "flinders_auv"
    assert scenario.station.name == "funnel_default"
    np.testing.assert_allclose(
        scenario.start.as_array, [50, 50, 5, math.radians(10), 0.3, 0, 0], atol=1e-12
    )
    np.testing.assert_allclose(scenario.dock.position, [150, 75, 10])
    assert scenario.current_north_m_s == 0.25 and scenario.current_east_m_s == 0.25
    assert scenario.limits.surge_thrust_n == 20.0
    assert scenario.limits.yaw_rate_rad_s == pytest.approx(math.radians(15))


def test_s1_values_converted() -> None:
    s1 = load_scenario("S1")  # case-insensitive name
    assert s1.formulation == "7-state"
    assert s1.start.heading_rad == pytest.approx(math.radians(10))
    assert s1.dock.heading_rad == pytest.approx(math.radians(225))
    assert s1.dock.arrival_heading_rad == pytest.approx(math.radians(45))
    assert s1.arrival_surge_m_s == 0.4
    assert s1.arrival_time_s == 120.0
    assert isinstance(s1.arrival_time_s, float)
    assert s1.objective == cfg.Objective(1.0, 0.0)
    assert s1.objective.kind == "energy"
    assert s1.no_fly_zones == ()
    assert s1.start.as_array.shape == (7,)


def test_s2_no_fly_zones() -> None:
    s2 = load_scenario("s2")
    assert isinstance(s2.no_fly_zones, tuple)
    assert s2.no_fly_zones == (
        cfg.NoFlyZone(65.0, 55.0, 6.0, 1.5),
        cfg.NoFlyZone(101.0, 62.0, 7.0, 2.0),
        cfg.NoFlyZone(106.0, 70.0, 7.0, 2.5),
    )
    np.testing.assert_array_equal(s2.no_fly_zones[1].center, [101.0, 62.0, 7.0])
    assert s2.no_fly_zones[1].center.shape == (3,)


def test_s3_free_arrival_and_min_time() -> None:
    s3 = load_scenario("s3")
    assert s3.arrival_surge_m_s is None
    assert s3.arrival_time_s is None
    assert s3.objective.kind == "time"
    assert (s3.objective.energy_weight, s3.objective.time_weight) == (0.0, 1.0)
    assert len(s3.no_fly_zones) == 3


def test_s4_ten_state() -> None:
    s4 = load_scenario("s4")
    assert s4.formulation == "10-state"
    assert s4.limits.thrust_rate_n_s == 0.5
    assert s4.limits.yaw_moment_rate_nm_s == 0.5


def test_vehicle_values() -> None:
    v = load_vehicle("flinders_auv")
    assert (v.mass_surge_kg, v.mass_heave_kg, v.inertia_yaw_kg_m2) == (31.43, 66.0, 8.33)
    assert (v.x_u, v.x_uu) == (-4.539, -18.157)
    assert (v.z_w, v.z_ww, v.n_r, v.n_rr) == (-17.0, -131.0, -4.0, -94.0)
    assert v.x_u / v.x_uu == pytest.approx(0.25, abs=1e-3)
    assert v.source == VEHICLE_FILE
    assert load_vehicle(VEHICLE_FILE) == v  # by path


def test_vehicle_actuators_are_what_the_sim_thrusters_deliver() -> None:
    """The guidance's actuators: section and the sim: thrusters agree (one truth, checked)."""
    act = load_vehicle("flinders_auv").actuators
    data = _raw(VEHICLE_FILE)["actuators"]
    assert dataclasses.asdict(act) == data
    np.testing.assert_array_equal(
        act.thrust_limits,
        [data["max_surge_thrust_n"], data["max_heave_thrust_n"], data["max_yaw_moment_nm"]],
    )
    sim = load_sim_vehicle("flinders_auv")
    np.testing.assert_allclose(sim.generalised_thrust_limits, act.thrust_limits, rtol=1e-12)
    assert sim.thruster_time_constant_s == act.thruster_time_constant_s


@pytest.mark.parametrize(
    ("actuator", "sim_key", "words"),
    [
        ("max_surge_thrust_n", "sim.thrusters.main_max_thrust_n", ("Tu limit",)),
        ("max_heave_thrust_n", "sim.thrusters.vertical.max_thrust_n", ("Tw limit",)),
        ("max_yaw_moment_nm", "sim.thrusters.lateral.max_thrust_n", ("Tr limit",)),
        ("thruster_time_constant_s", "sim.thrusters.time_constant_s", ("time constant",)),
    ],
)
def test_sim_thrusters_that_disagree_with_the_actuators_are_rejected(
    tmp_path: Path, actuator: str, sim_key: str, words: tuple[str, ...]
) -> None:
    data = _raw(VEHICLE_FILE)
    data["actuators"][actuator] *= 1.5
    path = _write(tmp_path, data, "vehicle.yaml")
    assert getattr(load_vehicle(path).actuators, actuator) == data["actuators"][actuator]
    with pytest.raises(ConfigError) as err:
        load_sim_vehicle(path)
    _assert_error(err, path, sim_key, *words, f"actuators.{actuator}")


def test_vehicle_without_actuators_is_rejected(tmp_path: Path) -> None:
    data = _raw(VEHICLE_FILE)
    del data["actuators"]
    path = _write(tmp_path, data, "vehicle.yaml")
    with pytest.raises(ConfigError) as err:
        load_vehicle(path)
    _assert_error(err, path, "actuators", "required key is missing")
    data = _raw(VEHICLE_FILE)
    data["actuators"]["max_yaw_moment_nm"] = -1.0
    path = _write(tmp_path, data, "vehicle.yaml")
    with pytest.raises(ConfigError) as err:
        load_vehicle(path)
    _assert_error(err, path, "actuators.max_yaw_moment_nm", "> 0")


def test_vehicle_file_comments_every_number() -> None:
    lines = VEHICLE_FILE.read_text(encoding="utf-8").splitlines()
    section = lines[[i for i, ln in enumerate(lines) if ln.startswith("reduced_model:")][0] + 1 :]
    for i, line in enumerate(section):
        if ":" in line and not line.lstrip().startswith("#"):
            assert section[i - 1].lstrip().startswith("#"), f"no provenance comment above {line!r}"


def test_station_values() -> None:
    st = load_station("funnel_default")
    assert (st.mouth_radius_m, st.throat_radius_m, st.sector_length_m) == (0.5, 0.15, 1.0)
    assert st.entrance_angle_rad == pytest.approx(math.radians(60))
    assert st.position_tolerance_m == 1.0
    assert st.heading_tolerance_rad == pytest.approx(math.radians(9))
    assert st.yaw_rate_tolerance_rad_s == pytest.approx(math.radians(6))
    assert (st.surge_tolerance_m_s, st.heave_tolerance_m_s) == (0.02, 0.02)


@pytest.mark.parametrize(
    ("heading_deg", "arrival_deg"),
    [(225, 45), (180, 0), (0, 180), (90, -90), (-90, 90), (350, 170)],
)
def test_arrival_heading_wrapped(heading_deg: float, arrival_deg: float) -> None:
    dock = cfg.DockPose(0.0, 0.0, 0.0, math.radians(heading_deg))
    assert dock.arrival_heading_rad == pytest.approx(math.radians(arrival_deg))
    assert -math.pi < dock.arrival_heading_rad <= math.pi


def test_sim_section_ignored_by_vehicle_loader(tmp_path: Path) -> None:
    data = _raw(VEHICLE_FILE)
    data["sim"] = {"anything": [1, 2, 3]}
    assert load_vehicle(_write(tmp_path, data, "v.yaml")).mass_surge_kg == 31.43


def test_config_dir_env_override(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "scenarios" / "zz.yaml").write_text("{}", encoding="utf-8")
    monkeypatch.setenv(cfg.CONFIG_DIR_ENV, str(tmp_path))
    assert cfg.default_config_dir() == tmp_path
    assert cfg.scenario_names() == ["zz"]
    monkeypatch.setenv(cfg.CONFIG_DIR_ENV, str(tmp_path / "missing"))
    with pytest.raises(ConfigError):
        cfg.default_config_dir()


# --------------------------------------------------------------------------------------------------
# Bad scenarios
# --------------------------------------------------------------------------------------------------


def _set(data: dict[str, Any], dotted: str, value: Any) -> None:
    node: Any = data
    parts = dotted.split(".")
    for part in parts[:-1]:
        node = node[int(part)] if isinstance(node, list) else node[part]
    last = parts[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def _del(data: dict[str, Any], dotted: str) -> None:
    node: Any = data
    parts = dotted.split(".")
    for part in parts[:-1]:
        node = node[part]
    del node[parts[-1]]


S2_ZONES = copy.deepcopy(_raw(CONFIG_DIR / "scenarios" / "s2.yaml")["no_fly_zones"])


def _s1_with(mutate: Callable[[dict[str, Any]], None]) -> dict[str, Any]:
    data = _raw(S1_FILE)
    mutate(data)
    return data


BAD_SCENARIOS: list[tuple[str, Callable[[dict[str, Any]], None], str, tuple[str, ...]]] = [
    ("missing top-level", lambda d: _del(d, "dock"), "dock", ("required key is missing",)),
    ("missing nested", lambda d: _del(d, "start.heading_deg"), "start.heading_deg", ("missing",)),
    ("missing current", lambda d: _del(d, "current_m_s.north"), "current_m_s.north", ("missing",)),
    (
        "unknown top-level",
        lambda d: _set(d, "speed", 3),
        "speed",
        ("unknown key 'speed'", "allowed keys"),
    ),
    (
        "unknown nested",
        lambda d: _set(d, "start.roll_deg", 0),
        "start.roll_deg",
        ("unknown", "heading_deg"),
    ),
    (
        "string for number",
        lambda d: _set(d, "start.north_m", "50"),
        "start.north_m",
        ("finite number",),
    ),
    ("bool for number", lambda d: _set(d, "dock.depth_m", True), "dock.depth_m", ("boolean",)),
    (
        "nan",
        lambda d: _set(d, "start.heading_deg", float("nan")),
        "start.heading_deg",
        ("got nan",),
    ),
    (
        "inf",
        lambda d: _set(d, "current_m_s.north", float("inf")),
        "current_m_s.north",
        ("got inf",),
    ),
    (
        "-inf",
        lambda d: _set(d, "limits.surge_thrust_n", -math.inf),
        "limits.surge_thrust_n",
        ("-inf",),
    ),
    (
        "yaw-rate limit 0",
        lambda d: _set(d, "limits.yaw_rate_deg_s", 0),
        "limits.yaw_rate_deg_s",
        ("> 0",),
    ),
    (
        "negative limit",
        lambda d: _set(d, "limits.heave_thrust_n", -1),
        "limits.heave_thrust_n",
        ("> 0",),
    ),
    ("negative depth", lambda d: _set(d, "start.depth_m", -1.0), "start.depth_m", (">= 0",)),
    ("arrival surge 0", lambda d: _set(d, "arrival.surge_m_s", 0.0), "arrival.surge_m_s", ("> 0",)),
    ("arrival time < 0", lambda d: _set(d, "arrival.time_s", -5), "arrival.time_s", ("> 0",)),
    ("arrival word", lambda d: _set(d, "arrival.time_s", "later"), "arrival.time_s", ("free",)),
    (
        "objective word",
        lambda d: _set(d, "objective", "fuel"),
        "objective",
        ("'fuel'", "energy, time"),
    ),
    ("objective type", lambda d: _set(d, "objective", 3), "objective", ("energy, time",)),
    (
        "objective key",
        lambda d: _set(d, "objective", {"energy": 1, "speed": 2}),
        "objective.speed",
        ("unknown",),
    ),
    (
        "objective zero",
        lambda d: _set(d, "objective", {"energy": 0, "time": 0}),
        "objective",
        ("> 0",),
    ),
    (
        "objective negative",
        lambda d: _set(d, "objective", {"energy": -1}),
        "objective.energy",
        (">= 0",),
    ),
    (
        "formulation",
        lambda d: _set(d, "formulation", "8-state"),
        "formulation",
        ("7-state, 10-state",),
    ),
    ("formulation int", lambda d: _set(d, "formulation", 7), "formulation", ("7-state",)),
    ("name type", lambda d: _set(d, "name", 5), "name", ("expected a string",)),
    ("section type", lambda d: _set(d, "start", [1, 2]), "start", ("expected a mapping", "list")),
    ("nfz list type", lambda d: _set(d, "no_fly_zones", {"a": 1}), "no_fly_zones", ("list",)),
    (
        "nfz zero radius",
        lambda d: _set(d, "no_fly_zones", [*S2_ZONES[:2], {**S2_ZONES[2], "radius_m": 0}]),
        "no_fly_zones[2].radius_m",
        ("> 0",),
    ),
    (
        "nfz negative radius",
        lambda d: _set(d, "no_fly_zones", [{**S2_ZONES[0], "radius_m": -1.5}]),
        "no_fly_zones[0].radius_m",
        ("> 0",),
    ),
    (
        "nfz unknown key",
        lambda d: _set(d, "no_fly_zones", [{**S2_ZONES[0], "height_m": 1}]),
        "no_fly_zones[0].height_m",
        ("unknown",),
    ),
    (
        "nfz missing key",
        lambda d: _set(d, "no_fly_zones", [S2_ZONES[0], {"north_m": 1, "east_m": 2, "depth_m": 3}]),
        "no_fly_zones[1].radius_m",
        ("missing",),
    ),
    (
        "nfz depth",
        lambda d: _set(d, "no_fly_zones", [{**S2_ZONES[0], "depth_m": -6}]),
        "no_fly_zones[0].depth_m",
        (">= 0",),
    ),
    (
        "start inside nfz",
        lambda d: _set(
            d,
            "no_fly_zones",
            [S2_ZONES[0], {"north_m": 50.8, "east_m": 50, "depth_m": 5, "radius_m": 2.0}],
        ),
        "no_fly_zones[1]",
        ("start position lies inside", "distance 0.8 m < radius 2.0 m"),
    ),
    (
        "start on nfz surface",
        lambda d: _set(
            d, "no_fly_zones", [{"north_m": 52, "east_m": 50, "depth_m": 5, "radius_m": 2.0}]
        ),
        "no_fly_zones[0]",
        ("start position", "= radius"),
    ),
    (
        "dock inside nfz",
        lambda d: _set(
            d,
            "no_fly_zones",
            [*S2_ZONES, {"north_m": 149, "east_m": 75, "depth_m": 10, "radius_m": 3}],
        ),
        "no_fly_zones[3]",
        ("dock position lies inside",),
    ),
    (
        "missing vehicle",
        lambda d: _set(d, "vehicle", "no_such_auv"),
        "vehicle",
        ("no_such_auv", "not found"),
    ),
    (
        "missing vehicle path",
        lambda d: _set(d, "vehicle", "nope/auv.yaml"),
        "vehicle",
        ("not found",),
    ),
    ("missing station", lambda d: _set(d, "station", "no_such_ds"), "station", ("no_such_ds",)),
]


@pytest.mark.parametrize(
    ("mutate", "key", "words"),
    [pytest.param(m, k, w, id=i) for i, m, k, w in BAD_SCENARIOS],
)
def test_bad_scenario(
    tmp_path: Path, mutate: Callable[[dict[str, Any]], None], key: str, words: tuple[str, ...]
) -> None:
    path = _write(tmp_path, _s1_with(mutate), "s1_bad.yaml")
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    _assert_error(err, path, key, *words)


def test_nan_and_inf_written_as_yaml_words(tmp_path: Path) -> None:
    text = S1_FILE.read_text(encoding="utf-8").replace("heading_deg: 10,", "heading_deg: .nan,")
    path = tmp_path / "nan.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    _assert_error(err, path, "start.heading_deg", "expected a finite number, got nan")

    text = S1_FILE.read_text(encoding="utf-8").replace("time_s: 120", "time_s: .inf")
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    _assert_error(err, path, "arrival.time_s", "got inf")


def test_free_and_mixed_objective_accepted(tmp_path: Path) -> None:
    def mutate(d: dict[str, Any]) -> None:
        d["arrival"] = {"surge_m_s": "free", "time_s": None}
        d["objective"] = {"energy": 1.0, "time": 0.1}
        del d["no_fly_zones"]

    s = load_scenario(_write(tmp_path, _s1_with(mutate), "ok.yaml"))
    assert s.arrival_surge_m_s is None and s.arrival_time_s is None
    assert s.objective == cfg.Objective(1.0, 0.1)
    assert s.objective.kind == "mixed"
    assert s.no_fly_zones == ()


def test_vehicle_path_relative_to_scenario(tmp_path: Path) -> None:
    (tmp_path / "v").mkdir()
    data = _raw(VEHICLE_FILE)
    data["name"] = "copy"
    _write(tmp_path / "v", data, "mine.yaml")
    scenario = load_scenario(
        _write(tmp_path, _s1_with(lambda d: _set(d, "vehicle", "v/mine.yaml")))
    )
    assert scenario.vehicle.name == "copy"


def test_bad_vehicle_referenced_by_scenario_names_vehicle_file(tmp_path: Path) -> None:
    data = _raw(VEHICLE_FILE)
    data["reduced_model"]["mass_heave_kg"] = -1.0
    vehicle = _write(tmp_path, data, "neg.yaml")
    scenario = _write(tmp_path, _s1_with(lambda d: _set(d, "vehicle", str(vehicle))))
    with pytest.raises(ConfigError) as err:
        load_scenario(scenario)
    _assert_error(err, vehicle, "reduced_model.mass_heave_kg", "> 0")


# --------------------------------------------------------------------------------------------------
# Bad vehicles and stations
# --------------------------------------------------------------------------------------------------

BAD_VEHICLES: list[tuple[str, str, Any, str, tuple[str, ...]]] = [
    (
        "negative mass",
        "reduced_model.mass_surge_kg",
        -31.43,
        "reduced_model.mass_surge_kg",
        ("> 0",),
    ),
    (
        "zero inertia",
        "reduced_model.inertia_yaw_kg_m2",
        0,
        "reduced_model.inertia_yaw_kg_m2",
        ("> 0",),
    ),
    (
        "positive drag",
        "reduced_model.drag_surge_linear_kg_s",
        4.5,
        "reduced_model.drag_surge_linear_kg_s",
        ("<= 0",),
    ),
    (
        "positive quad drag",
        "reduced_model.drag_yaw_quadratic_kg_m2",
        1,
        "reduced_model.drag_yaw_quadratic_kg_m2",
        ("<= 0",),
    ),
    (
        "string",
        "reduced_model.drag_heave_linear_kg_s",
        "-17",
        "reduced_model.drag_heave_linear_kg_s",
        ("string",),
    ),
    ("unknown top", "hull", {"length_m": 1.2}, "hull", ("unknown key 'hull'", "sim")),
    (
        "unknown nested",
        "reduced_model.mass_sway_kg",
        66.0,
        "reduced_model.mass_sway_kg",
        ("unknown",),
    ),
    ("section type", "reduced_model", 3, "reduced_model", ("expected a mapping",)),
]


@pytest.mark.parametrize(
    ("dotted", "value", "key", "words"),
    [pytest.param(d, v, k, w, id=i) for i, d, v, k, w in BAD_VEHICLES],
)
def test_bad_vehicle(
    tmp_path: Path, dotted: str, value: Any, key: str, words: tuple[str, ...]
) -> None:
    data = _raw(VEHICLE_FILE)
    _set(data, dotted, value)
    path = _write(tmp_path, data, "vehicle.yaml")
    with pytest.raises(ConfigError) as err:
        load_vehicle(path)
    _assert_error(err, path, key, *words)


def test_vehicle_missing_required(tmp_path: Path) -> None:
    data = _raw(VEHICLE_FILE)
    del data["reduced_model"]["drag_yaw_linear_kg_m2_s"]
    path = _write(tmp_path, data, "vehicle.yaml")
    with pytest.raises(ConfigError) as err:
        load_vehicle(path)
    _assert_error(err, path, "reduced_model.drag_yaw_linear_kg_m2_s", "required key is missing")


BAD_STATIONS: list[tuple[str, str, Any, str, tuple[str, ...]]] = [
    (
        "throat >= mouth",
        "geometry.throat_radius_m",
        0.6,
        "geometry.throat_radius_m",
        ("smaller than mouth",),
    ),
    ("zero sector", "geometry.sector_length_m", 0.0, "geometry.sector_length_m", ("> 0",)),
    ("angle > 360", "geometry.entrance_angle_deg", 400, "geometry.entrance_angle_deg", ("<= 360",)),
    (
        "fraction 0",
        "docking_enabling.heading_fraction_of_entrance_angle",
        0,
        "docking_enabling.heading_fraction_of_entrance_angle",
        ("> 0",),
    ),
    ("negative eps", "docking_enabling.surge_m_s", -0.02, "docking_enabling.surge_m_s", ("> 0",)),
    ("unknown", "docking_enabling.roll_deg", 1, "docking_enabling.roll_deg", ("unknown",)),
]


@pytest.mark.parametrize(
    ("dotted", "value", "key", "words"),
    [pytest.param(d, v, k, w, id=i) for i, d, v, k, w in BAD_STATIONS],
)
def test_bad_station(
    tmp_path: Path, dotted: str, value: Any, key: str, words: tuple[str, ...]
) -> None:
    data = _raw(STATION_FILE)
    _set(data, dotted, value)
    path = _write(tmp_path, data, "station.yaml")
    with pytest.raises(ConfigError) as err:
        load_station(path)
    _assert_error(err, path, key, *words)


# --------------------------------------------------------------------------------------------------
# File-level problems
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("loader", [load_scenario, load_vehicle, load_station])
def test_missing_file(tmp_path: Path, loader: Callable[[Path], object]) -> None:
    path = tmp_path / "nowhere.yaml"
    with pytest.raises(ConfigError) as err:
        loader(path)
    assert err.value.source == path
    assert str(path) in str(err.value) and "file not found" in str(err.value)


def test_unknown_scenario_name() -> None:
    with pytest.raises(ConfigError, match="no_such_scenario") as err:
        load_scenario("no_such_scenario")
    assert "s1" in str(err.value)  # lists the available names


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("name: s1\nstart: {north_m: 50, east_m: [\n", ("YAML syntax error", "line")),
        ("name: s1\n  bad: indent\n", ("YAML syntax error",)),
        ("name: s1\nname: s2\n", ("duplicate key 'name'",)),
        ("- 1\n- 2\n", ("top level", "list")),
        ("just a string\n", ("top level",)),
        ("", ("empty",)),
    ],
)
def test_bad_yaml_file(tmp_path: Path, text: str, words: tuple[str, ...]) -> None:
    path = tmp_path / "broken.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    message = str(err.value)
    assert "\n" not in message
    assert message.startswith(str(path) + ": ")
    for word in words:
        assert word in message, message


def test_error_is_one_line_and_value_error(tmp_path: Path) -> None:
    err = ConfigError(tmp_path / "x.yaml", "a.b", "first line\nsecond line")
    assert str(err) == f"{tmp_path / 'x.yaml'}: a.b: first line second line"
    assert isinstance(err, ValueError)
    assert "\n" not in str(ConfigError(None, "", "x\ny"))


def test_error_path_relative_to_cwd(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(CONFIG_DIR.parent)
    err = ConfigError(S1_FILE, "start.heading_deg", "expected a finite number, got nan")
    assert (
        str(err) == "config/scenarios/s1.yaml: start.heading_deg: expected a finite number, got nan"
    )


# --------------------------------------------------------------------------------------------------
# Generic validator
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Settings:
    rate_hz: float = field(metadata={"gt": 0.0, "max": 100.0})
    mode: Literal["fast", "safe"] = "safe"
    horizon: int = field(default=10, metadata={"min": 1})
    label: str | None = None
    gain: float | None = field(default=None, metadata={"gt": 0.0, "lt": 5.0})
    verbose: bool = False


def test_from_mapping_defaults_and_values() -> None:
    s = from_mapping(_Settings, {"rate_hz": 10}, None, "")
    assert s == _Settings(rate_hz=10.0)
    assert isinstance(s.rate_hz, float)
    s = from_mapping(
        _Settings,
        {"rate_hz": 2.5, "mode": "fast", "horizon": 3, "label": "x", "gain": 4.9, "verbose": True},
        None,
        "",
    )
    assert (s.mode, s.horizon, s.label, s.gain, s.verbose) == ("fast", 3, "x", 4.9, True)
    assert from_mapping(_Settings, {"rate_hz": 100, "gain": None}, None, "").gain is None


@pytest.mark.parametrize(
    ("data", "key", "words"),
    [
        ({}, "planner.rate_hz", ("required key is missing",)),
        ({"rate_hz": 0}, "planner.rate_hz", ("> 0",)),
        ({"rate_hz": 100.5}, "planner.rate_hz", ("<= 100",)),
        ({"rate_hz": "10"}, "planner.rate_hz", ("finite number",)),
        ({"rate_hz": False}, "planner.rate_hz", ("boolean",)),
        ({"rate_hz": 1, "mode": "slow"}, "planner.mode", ("fast, safe", "'slow'")),
        ({"rate_hz": 1, "horizon": 0}, "planner.horizon", (">= 1",)),
        ({"rate_hz": 1, "horizon": 2.5}, "planner.horizon", ("integer",)),
        ({"rate_hz": 1, "horizon": True}, "planner.horizon", ("integer",)),
        ({"rate_hz": 1, "label": 3}, "planner.label", ("string", "null")),
        ({"rate_hz": 1, "gain": 5.0}, "planner.gain", ("< 5",)),
        ({"rate_hz": 1, "gain": 0}, "planner.gain", ("> 0",)),
        ({"rate_hz": 1, "gain": float("nan")}, "planner.gain", ("nan",)),
        ({"rate_hz": 1, "verbose": "yes"}, "planner.verbose", ("true or false",)),
        (
            {"rate_hz": 1, "extra": 1, "more": 2},
            "planner.extra",
            ("'extra', 'more'", "rate_hz, mode"),
        ),
    ],
)
def test_from_mapping_rejects(
    tmp_path: Path, data: dict[str, Any], key: str, words: tuple[str, ...]
) -> None:
    source = tmp_path / "params.yaml"
    with pytest.raises(ConfigError) as err:
        from_mapping(_Settings, data, source, "planner")
    _assert_error(err, source, key, *words)


def test_from_mapping_rejects_non_mapping() -> None:
    with pytest.raises(ConfigError, match="expected a mapping"):
        from_mapping(_Settings, [1, 2], None, "planner")  # type: ignore[arg-type]


def test_from_mapping_programming_errors() -> None:
    with pytest.raises(TypeError):
        from_mapping(dict, {}, None, "")

    @dataclass(frozen=True)
    class Bad:
        items: list  # type: ignore[type-arg]

    with pytest.raises(TypeError):
        from_mapping(Bad, {"items": []}, None, "")


def test_load_settings(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        {
            "other": {"x": 1},
            "planner": {"rate_hz": 5, "mode": "fast"},
            "ctl": {"ros__parameters": {"rate_hz": 50}},
        },
        "params.yaml",
    )
    assert load_settings(_Settings, path, "planner") == _Settings(rate_hz=5.0, mode="fast")
    assert load_settings(_Settings, path, "ctl.ros__parameters").rate_hz == 50.0
    with pytest.raises(ConfigError) as err:
        load_settings(_Settings, path, "estimator")
    _assert_error(err, path, "estimator", "section is missing")
    with pytest.raises(ConfigError) as err:
        load_settings(_Settings, path, "other")
    _assert_error(err, path, "other.x", "unknown key 'x'")
    with pytest.raises(ConfigError, match="file not found"):
        load_settings(_Settings, tmp_path / "nope.yaml", "planner")


# --------------------------------------------------------------------------------------------------
# Magnitude bounds of physical quantities
# --------------------------------------------------------------------------------------------------

HUGE_VALUES: list[tuple[str, Any, str]] = [
    ("limits.surge_thrust_n", 1.0e308, "(0, 10000] N"),
    ("dock.north_m", 1.0e308, "[-100000, 100000] m"),
    ("start.east_m", -2.0e5, "[-100000, 100000] m"),
    ("start.depth_m", 12_000, "[0, 11000] m"),
    ("current_m_s.north", 30.0, "[-10, 10] m/s"),
    ("start.heading_deg", 720.0, "[-360, 360] deg"),
    ("arrival.time_s", 1.0e7, "(0, 1e+06] s"),
    ("limits.yaw_moment_nm", 1.0e6, "(0, 100000] N m"),
    ("limits.yaw_rate_deg_s", 400.0, "(0, 360] deg/s"),
]


@pytest.mark.parametrize(
    ("dotted", "value", "allowed"), HUGE_VALUES, ids=[d for d, _, _ in HUGE_VALUES]
)
def test_scenario_magnitude_bounds(tmp_path: Path, dotted: str, value: Any, allowed: str) -> None:
    path = _write(tmp_path, _s1_with(lambda d: _set(d, dotted, value)), "huge.yaml")
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    _assert_error(err, path, dotted, f"(allowed: {allowed})")
    assert err.value.out_of_range and err.value.allowed == allowed
    assert err.value.value == value


def test_bounds_accept_their_edges(tmp_path: Path) -> None:
    def mutate(d: dict[str, Any]) -> None:
        d["dock"].update(north_m=1.0e5, east_m=-1.0e5, depth_m=11_000.0, heading_deg=-360.0)
        d["limits"].update(surge_thrust_n=1.0e4, yaw_moment_nm=1.0e5, yaw_rate_deg_s=360.0)
        d["arrival"]["time_s"] = 1.0e6
        d["current_m_s"]["east"] = -10.0

    s = load_scenario(_write(tmp_path, _s1_with(mutate), "edges.yaml"))
    assert s.dock.position.tolist() == [1.0e5, -1.0e5, 11_000.0]
    assert (s.limits.surge_thrust_n, s.limits.yaw_moment_nm) == (1.0e4, 1.0e5)
    assert s.arrival_time_s == 1.0e6 and s.current_east_m_s == -10.0


def test_vehicle_and_station_bounds(tmp_path: Path) -> None:
    data = _raw(VEHICLE_FILE)
    data["sim"]["thrusters"]["main_max_thrust_n"] = 1.0e308
    path = _write(tmp_path, data, "vehicle.yaml")
    with pytest.raises(ConfigError) as err:
        load_sim_vehicle(path)
    _assert_error(err, path, "sim.thrusters.main_max_thrust_n", "(allowed: (0, 10000] N)")
    data = _raw(VEHICLE_FILE)
    data["sim"]["rigid_body"]["gravity_m_s2"] = 1.62  # the Moon
    path = _write(tmp_path, data, "vehicle.yaml")
    with pytest.raises(ConfigError) as err:
        load_sim_vehicle(path)
    _assert_error(err, path, "sim.rigid_body.gravity_m_s2", "[9.7, 9.9] m/s^2")
    data = _raw(STATION_FILE)
    data["geometry"]["mouth_radius_m"] = 500.0
    path = _write(tmp_path, data, "station.yaml")
    with pytest.raises(ConfigError) as err:
        load_station(path)
    _assert_error(err, path, "geometry.mouth_radius_m", "(0, 100] m")


def _settings_classes() -> list[type]:
    """Every settings dataclass the validator reads from config/ (schemas and node settings)."""
    from auv_dock_guidance.core.control import ControllerSettings
    from auv_dock_guidance.core.estimation import EstimatorSettings
    from auv_dock_guidance.core.idvd import IdvdSettings
    from auv_dock_guidance.core.pseudospectral.generator import PseudospectralSettings
    from auv_dock_guidance.core.replanner import ReplannerSettings
    from auv_dock_sim.campaigns.sampling import Interval, PoseSpread
    from auv_dock_sim.core.environment import NavigationNoise
    from auv_dock_sim.core.simulator import SimulatorSettings
    from auv_dock_sim.core.sitl import SitlSettings

    schemas = [
        v
        for module in (cfg.model, sim_params)
        for k, v in vars(module).items()
        if k.startswith("_") and k.endswith("Yaml") and isinstance(v, type)
    ]
    return [
        *schemas,
        cfg.Actuators,
        cfg.NoFlyZone,
        ControllerSettings,
        EstimatorSettings,
        IdvdSettings,
        PseudospectralSettings,
        ReplannerSettings,
        Interval,
        PoseSpread,
        NavigationNoise,
        SimulatorSettings,
        SitlSettings,
    ]


#: Float fields that are not physical quantities: dimensionless tuning numbers of the solvers.
_DIMENSIONLESS = {
    "guess_end_jerk",
    "retry_guess_end_jerk",
    "free_time_max_fraction",
    "hp_max_curvature_ratio",
    "check_tolerance_global",
    "check_tolerance_hp",
    "dense_bound_tolerance",
    "smooth_abs_eps",
}


def test_every_physical_quantity_has_a_documented_range() -> None:
    """No float of the configuration may be unbounded: each has a lower and an upper bound,
    and a field whose key names a unit (``_m``, ``_s``, ``_hz``, ``_n`` ...) carries it."""
    unbounded, unitless = [], []
    for cls in _settings_classes():
        hints = typing.get_type_hints(cls)
        for f in dataclasses.fields(cls):
            if hints[f.name] not in (float, float | None) or f.name in _DIMENSIONLESS:
                continue
            meta = f.metadata
            if not ({"min", "gt"} & meta.keys() and {"max", "lt"} & meta.keys()):
                unbounded.append(f"{cls.__name__}.{f.name}")
            elif f.name.rsplit("_", 1)[-1] in {
                "m",
                "s",
                "hz",
                "n",
                "nm",
                "kg",
                "deg",
            } and not meta.get("unit"):
                unitless.append(f"{cls.__name__}.{f.name}")
    assert not unbounded, f"floats without a range: {unbounded}"
    assert not unitless, f"ranges without a unit: {unitless}"


def test_quantity_metadata_and_range_text() -> None:
    assert cfg.THRUST_N("positive") == {"gt": 0.0, "max": 1.0e4, "unit": "N"}
    assert cfg.POSITION_M() == {"min": -1.0e5, "max": 1.0e5, "unit": "m"}
    assert cfg.BODY_M("negative") == {"min": -100.0, "lt": 0.0, "unit": "m"}
    assert cfg.DURATION_S("positive", max=10.0) == {"gt": 0.0, "max": 10.0, "unit": "s"}
    meta = cfg.ANGLE_DEG("positive", max=90.0, description="x")
    assert meta["description"] == "x" and cfg.describe_range(meta) == "(0, 90] deg"
    assert cfg.describe_range(cfg.FREQUENCY_HZ()) == "(0, 1000] Hz"
    assert cfg.describe_range(cfg.DEPTH_M()) == "[0, 11000] m"
    assert cfg.describe_range(cfg.HYDRODYNAMIC("nonpos")) == "[-1e+07, 0]"
    assert cfg.describe_range({"gt": 0.0}) == "(0, inf)"
    assert cfg.describe_range({}) == ""
    assert all(q.why and q.limit > 0 for q in cfg.QUANTITIES.values())


def test_check_value_names_the_given_key() -> None:
    from auv_dock_guidance.core.control import ControllerSettings

    assert cfg.check_value(ControllerSettings, "rate_hz", 20) == 20.0
    assert isinstance(cfg.check_value(ControllerSettings, "rate_hz", 20), float)
    with pytest.raises(ConfigError) as err:
        cfg.check_value(ControllerSettings, "rate_hz", 5000.0, key="--rate")
    assert str(err.value) == "--rate: must be <= 1000, got 5000.0 (allowed: (0, 1000] Hz)"
    with pytest.raises(ConfigError) as err:
        cfg.check_value(ControllerSettings, "rate_hz", "fast")
    assert err.value.expected == "a finite number" and not err.value.out_of_range
    assert err.value.allowed == "(0, 1000] Hz"
    with pytest.raises(TypeError):
        cfg.check_value(ControllerSettings, "no_such_field", 1.0)


def test_unknown_name_error_is_structured() -> None:
    with pytest.raises(cfg.UnknownNameError) as err:
        load_scenario("s99")
    assert (err.value.kind, err.value.name) == ("scenario", "s99")
    assert {"s1", "s5"} <= set(err.value.available)
    assert isinstance(err.value, ConfigError) and "no scenario named 's99'" in str(err.value)


# --------------------------------------------------------------------------------------------------
# YAML 1.2 numbers
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("1e5", 1.0e5),
        ("1.0e5", 1.0e5),
        ("1E-3", 1.0e-3),
        ("-2.5e+2", -250.0),
        (".5", 0.5),
        ("-.5", -0.5),
        ("+.5e1", 5.0),
        ("1.", 1.0),
        ("1_000.5", 1000.5),
        (".inf", math.inf),
    ],
)
def test_yaml12_floats(text: str, value: float) -> None:
    parsed = cfg.yaml_load(f"x: {text}")["x"]
    assert isinstance(parsed, float) and parsed == value


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("1", 1),
        ("-3", -3),
        ("0x10", 16),
        ("1e", "1e"),
        ("e5", "e5"),
        ("1.2.3", "1.2.3"),
        ("free", "free"),
        ("true", True),
        ("null", None),
    ],
)
def test_yaml12_non_floats_unchanged(text: str, value: Any) -> None:
    parsed = cfg.yaml_load(f"x: {text}")["x"]
    assert parsed == value and type(parsed) is type(value)


def test_yaml12_floats_in_a_scenario_and_a_node_file(tmp_path: Path) -> None:
    text = (
        S1_FILE.read_text(encoding="utf-8")
        .replace("north_m: 150,", "north_m: 1.5e2,")
        .replace("surge_m_s: 0.4", "surge_m_s: .4")
        .replace("time_s: 120", "time_s: 1.2E2")
    )
    assert "1.5e2" in text and "surge_m_s: .4" in text and "1.2E2" in text
    path = tmp_path / "yaml12.yaml"
    path.write_text(text, encoding="utf-8")
    s = load_scenario(path)
    assert (s.dock.north_m, s.arrival_surge_m_s, s.arrival_time_s) == (150.0, 0.4, 120.0)

    from auv_dock_guidance.core.control import ControllerSettings
    from auv_dock_guidance.nodes.parameters import load_node_settings

    node_file = tmp_path / "ctl.yaml"
    node_file.write_text(
        "ctl:\n  ros__parameters:\n    rate_hz: 2e1\n    lookahead_m: 1.5e0\n", encoding="utf-8"
    )
    (settings,) = load_node_settings(node_file, "ctl.ros__parameters", (ControllerSettings,))
    assert (settings.rate_hz, settings.lookahead_m) == (20.0, 1.5)


#: Modules that read YAML which is not configuration: rosbag2's metadata and QoS profiles.
_NOT_CONFIG_YAML = {"recording.py"}


def test_no_config_reader_bypasses_the_loader() -> None:
    """Every read of configuration YAML in the packages goes through core.config's loader."""
    root = CONFIG_DIR.parent
    loader = Path(inspect.getsourcefile(cfg.yaml_load) or "").resolve()
    offenders = [
        str(p.relative_to(root))
        for pkg in ("auv_dock_guidance", "auv_dock_sim")
        for p in (root / pkg).rglob("*.py")
        if p.name not in _NOT_CONFIG_YAML
        and p.resolve() != loader
        and ("yaml.safe_load(" in (text := p.read_text(encoding="utf-8")) or "yaml.load(" in text)
    ]
    assert not offenders, offenders


def test_error_without_a_file_starts_with_the_key() -> None:
    assert str(ConfigError(None, "--nodes", "must be <= 5000")) == "--nodes: must be <= 5000"


@dataclass(frozen=True)
class _Inner:
    speed_m_s: float = field(metadata=cfg.SPEED_M_S())


@dataclass(frozen=True)
class _Outer:
    inner: _Inner | None = None


def test_optional_nested_mapping_names_the_inner_key() -> None:
    with pytest.raises(ConfigError) as err:
        from_mapping(_Outer, {"inner": {"speed_m_s": 99.0}}, None, "top")
    assert err.value.key == "top.inner.speed_m_s" and "(or null)" not in str(err.value)
    with pytest.raises(ConfigError) as err:
        from_mapping(_Outer, {"inner": 3}, None, "top")
    assert err.value.key == "top.inner" and "(or null)" in str(err.value)
