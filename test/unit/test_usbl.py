"""The simulated USBL sensor (auv_dock_sim.core.usbl): schedule, latency, dropouts, outliers, range
limit, both noise forms, and its forward geometry against the estimator's independent inverse."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_dock_guidance.core.estimation import fix_to_position, position_to_fix
from auv_dock_sim.core.usbl import OUTLIER_RANGE_FACTOR, UsblSensor, UsblSettings, body_fix

STATION = np.array([180.0, 70.0, 11.0])


def _poses(n: int, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    return [
        (
            rng.uniform(-200.0, 200.0, 3) * [1, 1, 0.05] + [0, 0, 10],
            rng.uniform([-0.3, -0.5, -math.pi], [0.3, 0.5, math.pi]),
        )
        for _ in range(n)
    ]


def test_forward_geometry_agrees_with_the_estimators_inverse() -> None:
    """Two independent implementations (scipy Rotation here, the (3-3) matrix in the estimator)
    must agree: a sign or axis-order error in either fails this."""
    for p, att in _poses(50):
        rho, az, el = body_fix(p, att, STATION)
        assert np.allclose(position_to_fix(p, att, STATION), (rho, az, el), atol=1e-9)
        assert np.allclose(fix_to_position(p, att, rho, az, el), STATION, atol=1e-9)


def test_bearings_follow_the_body_axes() -> None:
    level = np.zeros(3)
    assert body_fix(np.zeros(3), level, [10.0, 0.0, 0.0]) == pytest.approx((10.0, 0.0, 0.0))
    _, az, _ = body_fix(np.zeros(3), level, [0.0, 10.0, 0.0])  # east: starboard
    assert az == pytest.approx(math.pi / 2)
    _, _, el = body_fix(np.zeros(3), level, [0.0, 0.0, 10.0])  # below
    assert el == pytest.approx(math.pi / 2)
    _, az, _ = body_fix(np.zeros(3), [0.0, 0.0, math.pi / 2], [0.0, 10.0, 0.0])  # heading east
    assert az == pytest.approx(0.0, abs=1e-12)


def _run(
    settings: UsblSettings,
    seconds: float,
    dt: float = 0.05,
    seed: int = 1,
    vehicle: np.ndarray | None = None,
) -> tuple[UsblSensor, list]:
    sensor = UsblSensor(settings, np.random.default_rng([seed, 1]))
    p = np.zeros(3) if vehicle is None else vehicle
    fixes = []
    for k in range(int(round(seconds / dt)) + 1):
        t = k * dt
        for f in sensor.poll(t, p, np.zeros(3), STATION):
            fixes.append((t, f))
    return sensor, fixes


def test_fixes_are_stamped_at_the_ping_and_delivered_after_the_acoustic_delay() -> None:
    s = UsblSettings(period_s=1.0, processing_delay_s=0.2, noise_coefficient=0.0)
    _, fixes = _run(s, 10.0)
    assert len(fixes) == 10  # the ping at t = 10 s is not delivered yet
    rng = float(np.linalg.norm(STATION))
    for k, (t_delivered, f) in enumerate(fixes):
        assert f.stamp_s == pytest.approx(k * 1.0)
        assert f.delivery_s == pytest.approx(f.stamp_s + 2.0 * rng / 1500.0 + 0.2)
        assert f.delivery_s <= t_delivered + 1e-9 < f.delivery_s + 0.05
        assert f.slant_range_m == pytest.approx(rng)
        assert np.allclose(f.perceived_position, STATION)


def test_infinite_sound_speed_delivers_at_the_ping() -> None:
    _, fixes = _run(UsblSettings(period_s=2.0, sound_speed_m_s=math.inf), 6.0)
    assert [t for t, _ in fixes] == pytest.approx([0.0, 2.0, 4.0, 6.0])


def test_dropout_rate_and_range_limit() -> None:
    sensor, fixes = _run(UsblSettings(period_s=0.5, dropout=0.3), 1000.0)
    assert sensor.pings == 2001
    assert sensor.dropouts + len(fixes) + sensor.pending == sensor.pings
    assert 0.26 < sensor.dropouts / sensor.pings < 0.34
    far, none = _run(UsblSettings(period_s=1.0, max_range_m=100.0), 5.0)
    assert none == [] and far.out_of_range == 6


def test_outliers_are_longer_and_flagged_at_the_set_rate() -> None:
    sensor, fixes = _run(
        UsblSettings(period_s=0.5, outlier_rate=0.1, noise_coefficient=0.0), 1000.0
    )
    true = float(np.linalg.norm(STATION))
    flagged = [f for _, f in fixes if f.outlier]
    assert 0 <= sensor.outliers - len(flagged) <= sensor.pending
    assert 0.08 < len(flagged) / len(fixes) < 0.12
    lo, hi = OUTLIER_RANGE_FACTOR
    assert all(lo * true - 1e-9 <= f.slant_range_m <= hi * true + 1e-9 for f in flagged)
    assert all(f.slant_range_m == pytest.approx(true) for _, f in fixes if not f.outlier)


def test_range_bearing_noise_has_the_data_sheet_sigmas() -> None:
    s = UsblSettings(
        period_s=0.05, range_sigma_fraction=0.001, bearing_sigma_deg=0.5, sound_speed_m_s=math.inf
    )
    _, fixes = _run(s, 200.0)
    rho0, az0, el0 = body_fix(np.zeros(3), np.zeros(3), STATION)
    rho = np.array([f.slant_range_m for _, f in fixes])
    az = np.array([f.azimuth_rad for _, f in fixes])
    assert np.std(rho - rho0) == pytest.approx(0.001 * rho0, rel=0.05)
    assert np.std(az - az0) == pytest.approx(math.radians(0.5), rel=0.05)
    assert fixes[0][1].range_noise_std_m == pytest.approx(0.001 * rho0)
    assert fixes[0][1].bearing_noise_std_rad == pytest.approx(math.radians(0.5))


def test_thesis_noise_is_the_per_axis_relative_error_of_5_35() -> None:
    s = UsblSettings(period_s=0.05, sound_speed_m_s=math.inf)
    vehicle = np.array([150.0, 40.0, 10.0])  # ~43 m from the station
    _, fixes = _run(s, 300.0, vehicle=vehicle)
    d = float(np.linalg.norm(STATION - vehicle))
    sigma = 4.1e-6 * d * d
    rel = np.array([f.perceived_position / STATION - 1.0 for _, f in fixes])
    assert np.std(rel, axis=0) == pytest.approx([sigma] * 3, rel=0.06)


def test_the_thesis_stream_is_not_reshuffled_by_the_event_features() -> None:
    """Dropouts and outliers change which pings give a clean fix, not the (5-35) noise of a ping:
    the offline scenarios keep their seeds' fixes."""
    plain = UsblSensor(UsblSettings(sound_speed_m_s=math.inf), np.random.default_rng([4, 1]))
    sensor = UsblSensor(
        UsblSettings(dropout=0.4, outlier_rate=0.3, sound_speed_m_s=math.inf),
        np.random.default_rng([4, 1]),
    )
    clean = 0
    for k in range(60):
        a = plain.measure(float(k), np.zeros(3), np.zeros(3), STATION)
        b = sensor.measure(float(k), np.zeros(3), np.zeros(3), STATION)
        if b is not None and not b.outlier:
            clean += 1
            assert np.allclose(b.perceived_position, a.perceived_position, atol=1e-9)
    assert sensor.dropouts > 10 and sensor.outliers > 5 and clean > 10


def test_the_two_noise_forms_exclude_each_other() -> None:
    with pytest.raises(ValueError, match="exclude each other"):
        UsblSettings(noise_coefficient=4.1e-6, range_sigma_fraction=0.001, bearing_sigma_deg=0.5)
    with pytest.raises(ValueError, match="needs both"):
        UsblSettings(range_sigma_fraction=0.001)


def test_range_bearing_covariance_matches_the_scatter_of_simulated_fixes() -> None:
    """The estimator's first-order covariance of a range + bearing fix against the scatter of
    the sensor's fixes turned into positions (geometry of both sides, one seed)."""
    from auv_dock_guidance.core.estimation import range_bearing_covariance

    vehicle, att = np.array([100.0, 20.0, 9.0]), np.array([0.05, -0.1, 0.7])
    s = UsblSettings(
        period_s=0.01, range_sigma_fraction=0.002, bearing_sigma_deg=1.0, sound_speed_m_s=math.inf
    )
    sensor = UsblSensor(s, np.random.default_rng([2, 1]))
    points = []
    for k in range(4000):
        f = sensor.measure(0.01 * k, vehicle, att, STATION)
        points.append(
            fix_to_position(vehicle, att, f.slant_range_m, f.azimuth_rad, f.elevation_rad)
        )
    rho, az, el = body_fix(vehicle, att, STATION)
    cov = range_bearing_covariance(att, rho, az, el, 0.002 * rho, math.radians(1.0))
    sample = np.cov(np.array(points).T)
    assert np.allclose(sample, cov, rtol=0.1, atol=0.02 * np.max(np.diag(cov)))
