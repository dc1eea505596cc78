"""The ``online:`` section of a scenario (auv_dock_guidance.core.config.online): the sensor, the
node overrides, and one-line errors naming file and key."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from auv_dock_guidance.core.config import ConfigError, default_config_dir, load_scenario


def _scenario_with(tmp_path: Path, online: object) -> Path:
    data = yaml.safe_load((default_config_dir() / "scenarios" / "s1.yaml").read_text())
    data["vehicle"] = str(default_config_dir() / "vehicles" / "flinders_auv.yaml")
    data["station"] = str(default_config_dir() / "stations" / "funnel_default.yaml")
    data["online"] = online
    path = tmp_path / "online.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_an_offline_scenario_has_no_online_section() -> None:
    assert load_scenario("s1").online is None


def test_range_bearing_sensor_and_overrides(tmp_path: Path) -> None:
    path = _scenario_with(
        tmp_path,
        {
            "usbl": {
                "period_s": 1,
                "range_sigma_fraction": 0.001,
                "bearing_sigma_deg": 0.5,
                "processing_delay_s": 0.2,
                "dropout": 0.1,
                "outlier_rate": 0.02,
                "max_range_m": 500,
            },
            "estimator": {"lock_fixes": 3},
            "planner": {"dock_change_sigmas": 1, "terminal_range_m": 25.0},
        },
    )
    online = load_scenario(path).online
    assert online is not None
    u = online.usbl
    assert u.range_bearing and u.period_s == 1.0 and u.max_range_m == 500.0
    assert u.latency_s(150.0) == pytest.approx(0.4)
    assert online.planner == {"dock_change_sigmas": 1.0, "terminal_range_m": 25.0}
    assert online.estimator_parameters() == {
        "noise_model": "range_bearing",
        "range_sigma_fraction": 0.001,
        "bearing_sigma_deg": 0.5,
        "lock_fixes": 3,
    }


def test_thesis_noise_form(tmp_path: Path) -> None:
    online = load_scenario(_scenario_with(tmp_path, {"usbl": {"period_s": 2.0}})).online
    assert online is not None and not online.usbl.range_bearing
    assert online.estimator_parameters() == {"noise_model": "thesis", "noise_coefficient": 4.1e-6}


@pytest.mark.parametrize(
    ("online", "key", "detail"),
    [
        (
            {
                "usbl": {
                    "noise_coefficient": 4e-6,
                    "range_sigma_fraction": 0.001,
                    "bearing_sigma_deg": 0.5,
                }
            },
            "online.usbl.range_sigma_fraction",
            "exclude each other",
        ),
        ({"usbl": {"range_sigma_fraction": 0.001}}, "online.usbl.bearing_sigma_deg", "needs both"),
        ({"usbl": {"period_s": -1.0}}, "online.usbl.period_s", ""),
        ({"usbl": {"dropout": 1.0}}, "online.usbl.dropout", ""),
        ({"usbl": {"ping_s": 1.0}}, "ping_s", "unknown"),
        ({"estimator": {"lock_fixes": 3}}, "online.usbl", "missing"),
        ({"usbl": {}, "sensor": {}}, "online.sensor", "unknown"),
        ({"usbl": {}, "estimator": {"lock_fixez": 3}}, "online.estimator.lock_fixez", "unknown"),
        ({"usbl": {}, "estimator": {"lock_fixes": 0}}, "online.estimator.lock_fixes", ""),
        (
            {"usbl": {}, "planner": {"dock_change_sigmas": "one"}},
            "online.planner.dock_change_sigmas",
            "",
        ),
        ("fast", "online", "mapping"),
    ],
)
def test_bad_values_name_file_and_key(
    tmp_path: Path, online: object, key: str, detail: str
) -> None:
    path = _scenario_with(tmp_path, online)
    with pytest.raises(ConfigError) as err:
        load_scenario(path)
    text = str(err.value)
    assert "\n" not in text and "online.yaml" in text and key in text and detail in text
