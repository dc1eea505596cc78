"""DS position estimation from USBL fixes (core/estimation.py) and the USBL fix generator
(auv_dock_sim/core/usbl.py): geometry round trips, the (5-35) noise model, filtering, gating and
every rejection reason."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_dock_guidance.core.estimation import (
    ACCEPTED,
    GATE,
    HELD,
    NO_NAVIGATION,
    OUT_OF_ORDER,
    PLAUSIBILITY,
    STALE,
    DockEstimator,
    EstimateUpdate,
    EstimatorSettings,
    EstimatorStats,
    NavigationPose,
    UsblMeasurement,
    chi2_quantile,
    fix_covariance,
    fix_to_position,
    line_of_sight_body,
    position_to_fix,
    relative_sigma,
    rotation_body_to_ned,
)
from auv_dock_sim.core.usbl import UsblSensor, UsblSettings

STATION = np.array([180.0, 70.0, 11.0])


def _sensor_of(rng: np.random.Generator, noise_coefficient: float = 4.1e-6) -> UsblSensor:
    """The simulator's USBL with (5-35) noise, fixes delivered at the ping (the thesis's)."""
    return UsblSensor(
        UsblSettings(noise_coefficient=noise_coefficient, sound_speed_m_s=math.inf), rng
    )


def _sensor(seed: int, noise_coefficient: float = 4.1e-6) -> UsblSensor:
    return _sensor_of(np.random.default_rng(seed), noise_coefficient)


def _random_pose(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    position = rng.uniform([-200, -200, 0], [200, 200, 50])
    attitude = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-3.1, 3.1)])
    return position, attitude


def test_rotation_is_orthonormal_and_yaw_only_case() -> None:
    rng = np.random.default_rng(1)
    for _ in range(50):
        rot = rotation_body_to_ned(*rng.uniform(-1.5, 1.5, 3))
        np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(rot) == pytest.approx(1.0)
    # heading 90 deg: body x points east
    np.testing.assert_allclose(
        rotation_body_to_ned(0, 0, math.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-12
    )


def test_line_of_sight_conventions() -> None:
    # azimuth about +z (down) from x: +90 deg is starboard; elevation positive below the plane
    np.testing.assert_allclose(line_of_sight_body(math.pi / 2, 0.0), [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(line_of_sight_body(0.0, math.pi / 2), [0, 0, 1], atol=1e-12)


def test_fix_round_trip_random() -> None:
    rng = np.random.default_rng(2)
    for _ in range(200):
        vehicle, attitude = _random_pose(rng)
        target = rng.uniform([-200, -200, 0], [200, 200, 50])
        rho, az, el = position_to_fix(vehicle, attitude, target)
        assert rho == pytest.approx(np.linalg.norm(target - vehicle))
        assert -math.pi <= az <= math.pi and -math.pi / 2 <= el <= math.pi / 2
        np.testing.assert_allclose(
            fix_to_position(vehicle, attitude, rho, az, el), target, atol=1e-9
        )


def test_usbl_zero_noise_round_trips_through_estimator_inverse() -> None:
    model = _sensor(3, noise_coefficient=0.0)
    rng = np.random.default_rng(4)
    for _ in range(50):
        vehicle, attitude = _random_pose(rng)
        f = model.measure(1.0, vehicle, attitude, STATION)
        assert f.range_noise_std_m == 0.0 and f.bearing_noise_std_rad == 0.0
        np.testing.assert_allclose(
            fix_to_position(vehicle, attitude, f.slant_range_m, f.azimuth_rad, f.elevation_rad),
            STATION,
            atol=1e-9,
        )


def test_usbl_noise_statistics_follow_5_35() -> None:
    # 40 m from the S5 station: sigma = 4.1e-6 * 1600; std per axis = coordinate * sigma
    vehicle = STATION - np.array([40.0, 0.0, 0.0])
    model = _sensor(5)
    n = 4000
    perceived = np.array(
        [model.measure(0.0, vehicle, np.zeros(3), STATION).perceived_position for _ in range(n)]
    )
    sigma = relative_sigma(40.0)
    assert sigma == pytest.approx(4.1e-6 * 1600.0)
    expected = STATION * sigma  # ~1.18, 0.46, 0.072 m
    np.testing.assert_allclose(perceived.std(axis=0), expected, rtol=0.06)
    np.testing.assert_allclose(perceived.mean(axis=0), STATION, atol=4 * expected.max() / n**0.5)


def test_usbl_is_seeded() -> None:
    a = _sensor(7).measure(0.0, np.zeros(3), np.zeros(3), STATION)
    b = _sensor(7).measure(0.0, np.zeros(3), np.zeros(3), STATION)
    c = _sensor(8).measure(0.0, np.zeros(3), np.zeros(3), STATION)
    assert a.slant_range_m == b.slant_range_m and a.slant_range_m != c.slant_range_m


def test_fix_covariance_floor() -> None:
    cov = fix_covariance(np.array([180.0, 0.0, 11.0]), 40.0, min_sigma_m=0.05)
    assert cov[0, 0] == pytest.approx((180 * relative_sigma(40.0)) ** 2)
    assert cov[1, 1] == pytest.approx(0.05**2)
    assert np.count_nonzero(cov - np.diag(np.diag(cov))) == 0


# -- filter ----------------------------------------------------------------------------------------


def _nav(t: float, position=(140.0, 70.0, 11.0), attitude=(0.0, 0.0, 0.0)) -> NavigationPose:
    return NavigationPose(t, np.array(position, dtype=float), np.array(attitude, dtype=float))


def _fix_of(t: float, target: np.ndarray, nav: NavigationPose) -> UsblMeasurement:
    rho, az, el = position_to_fix(nav.position, nav.attitude, target)
    return UsblMeasurement(t, rho, az, el)


def test_filter_converges_and_covariance_shrinks_as_information_adds() -> None:
    rng = np.random.default_rng(11)
    model = _sensor_of(rng)
    est = DockEstimator(EstimatorSettings())
    errors, traces = [], []
    for k in range(30):
        nav = _nav(
            10.0 * k,
            position=(140.0 + rng.uniform(-5, 5), 70.0 + rng.uniform(-5, 5), 10.0),
            attitude=(0.05, -0.03, rng.uniform(-3, 3)),
        )
        f = model.measure(nav.stamp_s, nav.position, nav.attitude, STATION)
        upd = est.update(
            UsblMeasurement(f.stamp_s, f.slant_range_m, f.azimuth_rad, f.elevation_rad),
            nav,
            now_s=nav.stamp_s,
        )
        assert upd.accepted, upd.reason
        errors.append(np.abs(est.position - STATION))
        traces.append(np.trace(est.covariance))
    assert np.all(np.diff(traces) < 0.0)  # static station: information only grows
    # the error sits within 4 sigma of the filter's own covariance on every axis
    assert np.all(errors[-1] < 4.0 * np.sqrt(np.diag(est.covariance)))
    assert est.accepted == 30 and est.rejected == 0


def test_filter_equals_inverse_variance_weighting_for_a_static_station() -> None:
    est = DockEstimator(EstimatorSettings())
    model = _sensor(12)
    z, w = [], []
    for k, pos in enumerate([(60, 40, 10), (120, 65, 10), (165, 70, 11)]):
        nav = _nav(float(k), position=pos)
        f = model.measure(float(k), nav.position, nav.attitude, STATION)
        upd = est.update(
            UsblMeasurement(f.stamp_s, f.slant_range_m, f.azimuth_rad, f.elevation_rad),
            nav,
            now_s=float(k),
        )
        assert upd.accepted, upd.reason
        z.append(upd.measured_position)
        w.append(1.0 / np.diag(upd.measurement_covariance))
    z, w = np.array(z), np.array(w)
    np.testing.assert_allclose(est.position, (w * z).sum(0) / w.sum(0), rtol=1e-10)
    np.testing.assert_allclose(np.diag(est.covariance), 1.0 / w.sum(0), rtol=1e-10)


def test_random_walk_process_noise_inflates_the_covariance() -> None:
    static = DockEstimator(EstimatorSettings())
    walking = DockEstimator(EstimatorSettings(process_noise_m2_s=0.01))
    for est in (static, walking):
        nav = _nav(0.0)
        assert est.update(_fix_of(0.0, STATION, nav), nav, 0.0).accepted
    assert np.trace(walking.covariance_at(100.0)) == pytest.approx(
        np.trace(static.covariance_at(100.0)) + 3.0
    )


def test_rejections_each_with_a_reason_and_no_change() -> None:
    est = DockEstimator(EstimatorSettings(max_fix_age_s=2.0, max_navigation_lag_s=0.5))
    nav = _nav(10.0)
    good = _fix_of(10.0, STATION, nav)
    assert est.update(good, nav, 10.0).accepted
    before = (est.position, est.covariance)
    nav20 = _nav(20.0)
    cases = {
        "non-finite": (UsblMeasurement(20.0, math.nan, 0.0, 0.0), nav20, 20.0),
        "inf": (UsblMeasurement(20.0, 40.0, math.inf, 0.0), nav20, 20.0),
        "outside": (UsblMeasurement(20.0, 1e5, 0.0, 0.0), nav20, 20.0),
        "stale": (_fix_of(20.0, STATION, nav20), nav20, 25.0),
        "out-of-order": (_fix_of(9.0, STATION, _nav(9.0)), _nav(9.0), 9.5),
        "repeated": (_fix_of(10.0, STATION, nav), nav, 10.0),
        "no navigation state yet": (_fix_of(20.0, STATION, nav20), None, 20.0),
        "navigation state at the fix time": (_fix_of(20.0, STATION, nav20), _nav(18.0), 20.0),
        "non-finite navigation": (
            _fix_of(20.0, STATION, nav20),
            _nav(20.0, position=(math.nan, 0, 0)),
            20.0,
        ),
        "outlier": (_fix_of(20.0, STATION + [0.0, 30.0, 0.0], nav20), nav20, 20.0),
    }
    category = {
        "non-finite": PLAUSIBILITY,
        "inf": PLAUSIBILITY,
        "outside": PLAUSIBILITY,
        "stale": STALE,
        "out-of-order": OUT_OF_ORDER,
        "repeated": OUT_OF_ORDER,
        "no navigation state yet": NO_NAVIGATION,
        "navigation state at the fix time": NO_NAVIGATION,
        "non-finite navigation": NO_NAVIGATION,
        "outlier": GATE,
    }
    for word, (fix, navigation, now) in cases.items():
        upd = est.update(fix, navigation, now)
        assert not upd.accepted, word
        expected = "not after" if word == "repeated" else word
        assert expected in upd.reason, (word, upd.reason)
        assert upd.category == category[word], (word, upd.category)
        np.testing.assert_array_equal(est.position, before[0])
        np.testing.assert_array_equal(est.covariance, before[1])
    assert est.rejected == len(cases)
    stats = est.stats
    assert (
        stats.rejected_plausibility,
        stats.rejected_stale,
        stats.rejected_out_of_order,
        stats.rejected_no_navigation,
        stats.rejected_gate,
    ) == (3, 1, 2, 3, 1)
    # and a good fix afterwards is still taken
    assert est.update(_fix_of(20.0, STATION, nav20), nav20, 20.0).accepted


def test_outlier_gate_is_the_chi_square_quantile() -> None:
    est = DockEstimator(EstimatorSettings(gate_probability=0.99))
    assert est.gate == pytest.approx(11.3449, rel=1e-4)


def test_prior_gates_the_first_fix() -> None:
    s = EstimatorSettings(prior_sigma_m=5.0)
    est = DockEstimator(s, prior_position=STATION)
    nav = _nav(0.0)
    upd = est.update(_fix_of(0.0, STATION + [100.0, 0.0, 0.0], nav), nav, 0.0)
    assert not upd.accepted and "outlier" in upd.reason
    without_prior = DockEstimator(EstimatorSettings())
    assert without_prior.position is None
    assert without_prior.update(_fix_of(0.0, STATION + [100.0, 0.0, 0.0], nav), nav, 0.0).accepted


# -- plausibility, lock and relock, counters -------------------------------------------------------


def _shift_mahalanobis2(before: np.ndarray, after: np.ndarray, covariance: np.ndarray) -> float:
    """How far an update moved the estimate, in the metric of the covariance it had before."""
    d = after - before
    return float(d @ np.linalg.solve(covariance, d))


def _noisy_fix(
    model: UsblSensor, nav: NavigationPose, target: np.ndarray = STATION
) -> UsblMeasurement:
    f = model.measure(nav.stamp_s, nav.position, nav.attitude, target)
    return UsblMeasurement(
        f.stamp_s,
        f.slant_range_m,
        f.azimuth_rad,
        f.elevation_rad,
        f.range_noise_std_m,
        f.bearing_noise_std_rad,
    )


def _wild_fixes(t: float, nav: NavigationPose) -> dict[str, UsblMeasurement]:
    good = _fix_of(t, STATION, nav)
    above = _fix_of(t, STATION - [0.0, 0.0, 20.0], nav)  # station 9 m above the surface
    return {
        "azimuth 100 rad": UsblMeasurement(t, good.slant_range_m, 100.0, good.elevation_rad),
        "azimuth 45 (degrees sent as radians)": UsblMeasurement(t, good.slant_range_m, 45.0, 0.0),
        "NaN range": UsblMeasurement(t, math.nan, good.azimuth_rad, good.elevation_rad),
        "range 1e9": UsblMeasurement(t, 1e9, good.azimuth_rad, good.elevation_rad),
        "elevation 3 rad": UsblMeasurement(t, good.slant_range_m, good.azimuth_rad, 3.0),
        "negative range noise": UsblMeasurement(
            t, good.slant_range_m, good.azimuth_rad, good.elevation_rad, -1.0, 0.01
        ),
        "NaN bearing noise": UsblMeasurement(
            t, good.slant_range_m, good.azimuth_rad, good.elevation_rad, 1.0, math.nan
        ),
        "bearing noise 1 rad": UsblMeasurement(
            t, good.slant_range_m, good.azimuth_rad, good.elevation_rad, 1.0, 1.0
        ),
        "station above the surface": above,
    }


def test_a_wild_first_fix_is_rejected_and_leaves_no_estimate() -> None:
    est = DockEstimator(EstimatorSettings())
    nav = _nav(10.0)
    wild = _wild_fixes(10.0, nav)
    for name, fix in wild.items():
        upd = est.update(fix, nav, 10.0)
        assert not upd.accepted and upd.category == PLAUSIBILITY, (name, upd.reason)
        assert est.position is None and est.covariance is None, name
    assert est.stats.rejected_plausibility == len(wild) and est.stats.processed == len(wild)
    # the first plausible fix then initialises the estimate, at once (lock_fixes 1)
    upd = est.update(_fix_of(10.0, STATION, nav), nav, 10.0)
    assert upd.accepted and upd.reason == "accepted (first fix)"
    np.testing.assert_allclose(est.position, STATION, atol=1e-9)
    # and the same wild fixes later leave the running estimate exactly as it is
    before = (est.position, est.covariance)
    nav20 = _nav(20.0)
    for name, fix in _wild_fixes(20.0, nav20).items():
        upd = est.update(fix, nav20, 20.0)
        assert not upd.accepted and upd.category == PLAUSIBILITY, (name, upd.reason)
        np.testing.assert_array_equal(est.position, before[0])
        np.testing.assert_array_equal(est.covariance, before[1])


def test_bearings_are_rejected_not_wrapped_but_float32_pi_passes() -> None:
    est = DockEstimator(EstimatorSettings())
    nav = _nav(0.0, position=(220.0, 70.0, 11.0))  # station dead astern: azimuth pi
    upd = est.update(UsblMeasurement(0.0, 40.0, 100.0, 0.0), nav, 0.0)
    assert "azimuth 100 rad outside [-pi, pi]" in upd.reason and "not wrapped" in upd.reason
    pi32 = float(np.float32(np.pi))
    assert pi32 > math.pi
    upd = est.update(UsblMeasurement(0.0, 40.0, pi32, 0.0), nav, 0.0)
    assert upd.accepted, upd.reason
    np.testing.assert_allclose(est.position, STATION, atol=1e-4)


def test_reported_noise_is_optional_and_s5_fixes_pass_with_the_defaults() -> None:
    """S5's fixes (from its start 133 m out, then every 40 s), with the noise the simulator
    reports, are plausible with the default bounds; the first one is the first estimate."""
    for seed in range(20):
        model = _sensor(seed)
        est = DockEstimator(EstimatorSettings())
        for k, position in enumerate([(50.0, 50.0, 5.0), (100.0, 60.0, 8.0), (140.0, 65.0, 10.0)]):
            nav = _nav(40.0 * k, position=position, attitude=(0.0, 0.0, 0.3))
            upd = est.update(_noisy_fix(model, nav), nav, 40.0 * k)
            assert upd.category != PLAUSIBILITY, (seed, k, upd.reason)  # (the gate may say no)
            if k == 0:
                assert upd.accepted and upd.reason == "accepted (first fix)"
    no_noise = UsblMeasurement(0.0, 40.0, 0.0, 0.0)
    assert no_noise.range_noise_std_m is None and no_noise.bearing_noise_std_rad is None
    exact = UsblMeasurement(0.0, 40.0, 0.0, 0.0, 0.0, 0.0)  # a noise-free simulator says 0
    for fix in (no_noise, exact):
        est = DockEstimator(EstimatorSettings())
        assert est.update(fix, _nav(0.0), 0.0).accepted


def test_a_wrong_but_plausible_first_fix_is_relocked_onto_the_truth() -> None:
    settings = EstimatorSettings()
    assert (settings.lock_fixes, settings.relock_after) == (1, 3)
    est = DockEstimator(settings)
    model = _sensor(21)
    wrong = STATION + np.array([25.0, -10.0, 1.0])
    nav = _nav(0.0)
    assert est.update(_fix_of(0.0, wrong, nav), nav, 0.0).accepted  # plausible: taken
    np.testing.assert_allclose(est.position, wrong, atol=1e-9)
    relocked_at = None
    for k in range(1, 8):
        nav = _nav(10.0 * k, position=(140.0 + 3.0 * k, 68.0, 10.5), attitude=(0.02, 0.0, 0.2))
        before, cov_before = est.position, est.covariance_at(nav.stamp_s)
        upd = est.update(_noisy_fix(model, nav), nav, nav.stamp_s)
        if relocked_at is None and upd.accepted:
            relocked_at = k
            assert "relock 1 on the last 3 fixes" in upd.reason, upd.reason
        elif relocked_at is None:
            assert upd.category == GATE and f"{k} of 3 mutually consistent" in upd.reason
            # before the relock the estimate moved no more than the gate allows (here: not at all)
            assert _shift_mahalanobis2(before, est.position, cov_before) <= est.gate
            np.testing.assert_array_equal(est.position, wrong)
        else:
            assert upd.accepted and upd.category == ACCEPTED, upd.reason  # normal updates again
    assert relocked_at == 3
    assert est.stats.relocks == 1 and est.stats.rejected_gate == 2
    sd = np.sqrt(np.diag(est.covariance))
    assert np.all(np.abs(est.position - STATION) < 4.0 * sd), (est.position, sd)


def test_without_relock_a_wrong_first_fix_locks_the_filter_out() -> None:
    """The behaviour relock_after guards against: every good fix is then an 'outlier'."""
    est = DockEstimator(EstimatorSettings(relock_after=0))
    nav = _nav(0.0)
    wrong = STATION + np.array([25.0, -10.0, 1.0])
    assert est.update(_fix_of(0.0, wrong, nav), nav, 0.0).accepted
    for k in range(1, 10):
        nav = _nav(float(k))
        assert est.update(_fix_of(float(k), STATION, nav), nav, float(k)).category == GATE
    np.testing.assert_array_equal(est.position, wrong)
    assert est.stats.relocks == 0 and est.stats.rejected_gate == 9


def test_lock_on_n_mutually_consistent_fixes() -> None:
    est = DockEstimator(EstimatorSettings(lock_fixes=3))
    model = _sensor(22)
    nav = _nav(0.0)
    upd = est.update(_fix_of(0.0, STATION + np.array([25.0, -10.0, 1.0]), nav), nav, 0.0)
    assert upd.category == HELD and "1 of 3" in upd.reason and est.position is None
    reasons = []
    for k in range(1, 4):
        nav = _nav(float(k))
        upd = est.update(_noisy_fix(model, nav), nav, float(k))
        reasons.append(upd.reason)
    # the wrong fix is dropped from the run by the first good one, which then starts it
    assert reasons[0].endswith("1 of 3 mutually consistent fixes")
    assert reasons[1].endswith("2 of 3 mutually consistent fixes")
    assert reasons[2].startswith("accepted (locked on 3 mutually consistent fixes: chi-square")
    assert est.stats.held == 3 and est.stats.accepted == 1 and est.stats.relocks == 0
    assert np.all(np.abs(est.position - STATION) < 4.0 * np.sqrt(np.diag(est.covariance)))


def test_an_outlier_burst_never_moves_the_estimate_beyond_the_gate() -> None:
    rng = np.random.default_rng(23)
    model = _sensor_of(rng)
    est = DockEstimator(EstimatorSettings())
    for k in range(3):
        nav = _nav(float(k))
        assert est.update(_noisy_fix(model, nav), nav, float(k)).accepted
    counts: dict[str, int] = {}
    n_burst = 1000
    for k in range(3, 3 + n_burst):
        nav = _nav(
            float(k),
            position=(140.0 + rng.uniform(-3, 3), 65.0 + rng.uniform(-3, 3), 10.0),
            attitude=(0.0, 0.0, rng.uniform(-3, 3)),
        )
        offset = rng.normal(size=3)
        offset *= rng.uniform(0.0, 30.0) / np.linalg.norm(offset)  # within 30 m, any direction
        before, cov_before = est.position, est.covariance_at(nav.stamp_s)
        upd = est.update(_fix_of(nav.stamp_s, STATION + offset, nav), nav, nav.stamp_s)
        counts[upd.category] = counts.get(upd.category, 0) + 1
        assert not upd.reason.startswith("accepted: relock")
        assert _shift_mahalanobis2(before, est.position, cov_before) <= est.gate * (1 + 1e-9)
        if not upd.accepted:
            np.testing.assert_array_equal(est.position, before)
    stats = est.stats
    assert stats.processed == 3 + n_burst and stats.relocks == 0
    assert (stats.accepted - 3, stats.rejected_gate, stats.rejected_plausibility) == (
        counts.get(ACCEPTED, 0),
        counts.get(GATE, 0),
        counts.get(PLAUSIBILITY, 0),
    )
    assert sum(counts.values()) == n_burst
    # the burst exercised every path: gated out, above the surface, and inside the gate
    assert min(counts.get(c, 0) for c in (ACCEPTED, GATE, PLAUSIBILITY)) > 0, counts


def test_stats_snapshot_and_settings_checks() -> None:
    est = DockEstimator(EstimatorSettings())
    snapshot = est.stats
    nav = _nav(0.0)
    est.update(_fix_of(0.0, STATION, nav), nav, 0.0)
    assert snapshot == EstimatorStats() and est.stats.accepted == 1  # a copy, not a view
    with pytest.raises(AttributeError):
        snapshot.accepted = 5  # type: ignore[misc]
    assert est.stats.as_dict() == {
        "accepted": 1,
        "held": 0,
        "relocks": 0,
        "rejected_plausibility": 0,
        "rejected_stale": 0,
        "rejected_out_of_order": 0,
        "rejected_no_navigation": 0,
        "rejected_gate": 0,
        "rejected": 0,
        "processed": 1,
    }
    assert isinstance(est.update(_fix_of(0.5, STATION, nav), nav, 0.5), EstimateUpdate)
    with pytest.raises(ValueError, match="relock_after"):
        DockEstimator(EstimatorSettings(relock_after=1))
    with pytest.raises(ValueError, match="max_station_depth_m"):
        DockEstimator(EstimatorSettings(min_station_depth_m=50.0, max_station_depth_m=40.0))


def test_range_bearing_noise_model_is_consistent_with_range_bearing_fixes() -> None:
    """With ``noise_model: range_bearing`` the filter's covariance is the one of the fixes it
    gets: normalised estimation errors over seeds average 3 (3 DoF)."""
    import math as _m

    from auv_dock_sim.core.usbl import UsblSensor, UsblSettings

    station = np.array([180.0, 70.0, 11.0])
    vehicle, att = np.array([60.0, 10.0, 8.0]), np.array([0.0, 0.05, 0.6])
    sensor_settings = UsblSettings(
        period_s=1.0, range_sigma_fraction=0.001, bearing_sigma_deg=0.5, sound_speed_m_s=_m.inf
    )
    settings = EstimatorSettings(
        noise_model="range_bearing",
        range_sigma_fraction=0.001,
        bearing_sigma_deg=0.5,
        min_sigma_m=1e-6,
    )
    nees, rejected = [], 0
    for seed in range(150):
        sensor = UsblSensor(sensor_settings, np.random.default_rng([seed, 1]))
        est = DockEstimator(settings)
        for k in range(10):
            f = sensor.measure(float(k), vehicle, att, station)
            up = est.update(
                UsblMeasurement(f.stamp_s, f.slant_range_m, f.azimuth_rad, f.elevation_rad),
                NavigationPose(f.stamp_s, vehicle, att),
                f.stamp_s,
            )
            rejected += not up.accepted  # the 0.999 gate rejects ~1 in 1000 good fixes
        err = est.position - station
        nees.append(float(err @ np.linalg.solve(est.covariance, err)))
    assert 2.4 < np.mean(nees) < 3.6
    assert rejected <= 8


def test_navigation_history_interpolates_the_pose_at_a_late_fixs_ping_time() -> None:
    from scipy.spatial.transform import Rotation

    from auv_dock_guidance.core.estimation import NavigationHistory

    history = NavigationHistory(span_s=2.0)
    assert history.at(0.0) is None

    def yaw(t: float) -> float:
        return 3.0 + 0.3 * t  # crosses +-pi at t ~ 0.47 s

    for k in range(60):  # 20 Hz for 3 s
        t = 0.05 * k
        history.append(
            NavigationPose(
                t,
                np.array([1.2 * t, 0.0, 10.0]),
                np.array([0.0, 0.05, math.atan2(math.sin(yaw(t)), math.cos(yaw(t)))]),
            )
        )
    assert len(history) in (40, 41)  # 2 s span (float edge at 0.95 s)
    pose = history.at(2.4371)
    assert pose.stamp_s == 2.4371
    assert pose.position == pytest.approx([1.2 * 2.4371, 0.0, 10.0])
    expected = Rotation.from_euler("ZYX", [yaw(2.4371), 0.05, 0.0])
    got = Rotation.from_euler("ZYX", pose.attitude[::-1])
    assert (got.inv() * expected).magnitude() < 1e-9
    assert history.at(0.1).stamp_s == pytest.approx(0.975, abs=0.03)  # before: the oldest pose
    assert history.at(9.0).stamp_s == pytest.approx(2.95)  # after: the newest, own stamp
    with pytest.raises(ValueError, match="not after"):
        history.append(NavigationPose(2.95, np.zeros(3), np.zeros(3)))


# -- constant-velocity (moving station) model ------------------------------------------------------

TOWED_START = np.array([170.0, 80.0, 11.0])
TOWED_VELOCITY = np.array([0.4, -0.2, 0.0])  # m/s: a station towed behind a ship
TOWED_VEHICLE = _nav(0.0, position=(150.0, 70.0, 8.0), attitude=(0.0, 0.0, 0.3))
RANGE_SIGMA_FRACTION, BEARING_SIGMA_DEG = 0.001, 0.5


def _towed_settings(**kw) -> EstimatorSettings:
    """Constant velocity (unless ``motion_model`` is given) and range + bearing fixes with the
    noise of :func:`_range_bearing_fix` (no floor)."""
    kw.setdefault("motion_model", "constant_velocity")
    return EstimatorSettings(
        noise_model="range_bearing",
        range_sigma_fraction=RANGE_SIGMA_FRACTION,
        bearing_sigma_deg=BEARING_SIGMA_DEG,
        min_sigma_m=1e-6,
        **kw,
    )


def _range_bearing_fix(rng: np.random.Generator, t: float, target: np.ndarray) -> UsblMeasurement:
    """A fix of ``target`` from the fixed vehicle pose with Gaussian range and bearing noise."""
    rho, az, el = position_to_fix(TOWED_VEHICLE.position, TOWED_VEHICLE.attitude, target)
    bearing = math.radians(BEARING_SIGMA_DEG)
    return UsblMeasurement(
        t,
        rho * (1.0 + RANGE_SIGMA_FRACTION * rng.normal()),
        az + bearing * rng.normal(),
        el + bearing * rng.normal(),
    )


def _at(t: float) -> NavigationPose:
    return NavigationPose(t, TOWED_VEHICLE.position, TOWED_VEHICLE.attitude)


def test_constant_velocity_tracks_a_towed_station_the_static_model_lags() -> None:
    """60 fixes at 1 Hz of a station at (0.4, -0.2) m/s: the constant-velocity filter's velocity
    converges (within 3 sigma and 5 cm/s) and its position follows the station and predicts it
    ahead; the static filter on the same fixes stays behind, its error growing with v t."""
    rng = np.random.default_rng(31)
    cv = DockEstimator(_towed_settings())
    static = DockEstimator(_towed_settings(motion_model="static"))
    assert cv.velocity is None and cv.position_at(0.0) is None and cv.covariance_at(0.0) is None
    cv_errors, static_errors = [], []
    for k in range(61):
        t = float(k)
        truth = TOWED_START + TOWED_VELOCITY * t
        fix = _range_bearing_fix(rng, t, truth)
        cv.update(fix, _at(t), t)
        static.update(fix, _at(t), t)
        cv_errors.append(np.linalg.norm(cv.position_at(t) - truth))
        static_errors.append(np.linalg.norm(static.position_at(t) - truth))
    assert cv.stats.accepted == 61 and cv.stamp_s == 60.0
    # the velocity: [v_n, v_e, 0], within 3 sigma of its own covariance and a few cm/s
    v, v_cov = cv.velocity, cv.velocity_covariance
    assert v.shape == (3,) and v_cov.shape == (3, 3) and v[2] == 0.0
    assert np.all(v_cov[2] == 0.0) and np.all(v_cov[:, 2] == 0.0)
    sd = np.sqrt(np.diag(v_cov)[:2])
    assert np.all(np.abs(v - TOWED_VELOCITY)[:2] < 3.0 * sd), (v, sd)
    assert np.all(np.abs(v - TOWED_VELOCITY) < 0.05), v
    # the position follows the station (after the first few fixes), and 10 s ahead of the last
    # fix the prediction is within 3 sigma of the predicted covariance, which has grown
    assert max(cv_errors[10:]) < 0.6, cv_errors
    ahead = cv.position_at(70.0) - (TOWED_START + TOWED_VELOCITY * 70.0)
    cov_ahead = cv.covariance_at(70.0)
    assert float(ahead @ np.linalg.solve(cov_ahead, ahead)) < 14.2  # chi-square 3 DoF, 0.997
    grown = np.diag(cov_ahead) - np.diag(cv.covariance)
    assert np.all(grown[:2] > 0.0) and grown[2] == 0.0  # the depth is constant
    np.testing.assert_array_equal(cv.position_at(60.0), cv.position)  # at stamp_s: itself
    np.testing.assert_array_equal(cv.covariance_at(60.0), cv.covariance)
    np.testing.assert_array_equal(cv.position_at(50.0), cv.position)  # not back in time
    # the static model lags: its error grows about with |v| t, to over 20 m at 60 s
    assert static.velocity is None and static.velocity_covariance is None
    np.testing.assert_array_equal(static.position_at(70.0), static.position)
    assert static_errors[60] > 20.0 and static_errors[60] > 50.0 * cv_errors[60]
    assert static_errors[20] < static_errors[40] < static_errors[60]


def test_constant_velocity_estimation_error_is_consistent_with_its_covariance() -> None:
    """NEES over 50 seeded runs of a station that moves as the model says (its velocity a random
    walk of the filter's acceleration noise): the position (3 DoF) and horizontal velocity
    (2 DoF) errors normalised by their covariances sum to the state dimension 5 on average. A
    station at exactly constant velocity gives about 3 (the acceleration noise is then
    conservative), ten times the acceleration noise in the truth about 20."""
    settings = _towed_settings()
    a, dt = settings.acceleration_noise_m2_s3, 1.0
    q_axis = a * np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]])
    nees_position, nees_velocity = [], []
    for seed in range(50):
        rng = np.random.default_rng([seed, 23])
        est = DockEstimator(settings)
        position, velocity = TOWED_START.copy(), TOWED_VELOCITY[:2].copy()
        truth = {}
        for k in range(61):
            t = k * dt
            if k:
                for axis in range(2):
                    w = rng.multivariate_normal(np.zeros(2), q_axis)
                    position[axis] += velocity[axis] * dt + w[0]
                    velocity[axis] += w[1]
            truth[t] = (position.copy(), velocity.copy())
            est.update(_range_bearing_fix(rng, t, position), _at(t), t)
        true_position, true_velocity = truth[est.stamp_s]
        e_p = est.position - true_position
        e_v = est.velocity[:2] - true_velocity
        nees_position.append(float(e_p @ np.linalg.solve(est.covariance, e_p)))
        nees_velocity.append(float(e_v @ np.linalg.solve(est.velocity_covariance[:2, :2], e_v)))
    total = np.mean(nees_position) + np.mean(nees_velocity)
    assert 0.7 * 5 <= total <= 1.4 * 5, (np.mean(nees_position), np.mean(nees_velocity))
    assert 0.6 * 2 <= np.mean(nees_velocity) <= 1.5 * 2


def test_constant_velocity_gate_rejects_an_outlier_off_the_track() -> None:
    rng = np.random.default_rng(32)
    est = DockEstimator(_towed_settings())
    for k in range(30):
        t = float(k)
        fix = _range_bearing_fix(rng, t, TOWED_START + TOWED_VELOCITY * t)
        assert est.update(fix, _at(t), t).accepted
    before = (est.position, est.covariance, est.velocity, est.velocity_covariance, est.stamp_s)
    t = 30.0
    off_track = TOWED_START + TOWED_VELOCITY * t + np.array([-12.0, 25.0, 0.0])
    upd = est.update(_range_bearing_fix(rng, t, off_track), _at(t), t)
    assert not upd.accepted and upd.category == GATE and "outlier" in upd.reason, upd.reason
    assert upd.mahalanobis2 > est.gate
    for was, now in zip(
        before, (est.position, est.covariance, est.velocity, est.velocity_covariance, est.stamp_s)
    ):
        np.testing.assert_array_equal(now, was)
    # the next fix on the track is taken (the outlier started no relock)
    t = 31.0
    upd = est.update(_range_bearing_fix(rng, t, TOWED_START + TOWED_VELOCITY * t), _at(t), t)
    assert upd.accepted and upd.category == ACCEPTED, upd.reason
    assert est.stats.rejected_gate == 1 and est.stats.relocks == 0 and est.candidates == 0


def test_constant_velocity_lock_prior_and_closed_form_prediction() -> None:
    """A lock on one fix: position z +- R, velocity 0 +- velocity_prior_sigma_m_s; predicted
    T later the position covariance is R + (sigma_v^2 T^2 + a T^3/3) on the horizontal axes
    + q T on all three. Predictions compose: over 3 s then 2 s equals over 5 s, which holds
    only with the white-noise-acceleration model's cross terms a dt^2/2."""
    settings = _towed_settings(
        process_noise_m2_s=0.002, acceleration_noise_m2_s3=0.01, velocity_prior_sigma_m_s=0.5
    )
    est = DockEstimator(settings)
    upd = est.update(
        _range_bearing_fix(np.random.default_rng(34), 10.0, TOWED_START), _at(10.0), 10.0
    )
    assert upd.accepted and upd.reason == "accepted (first fix)"
    np.testing.assert_array_equal(est.position, upd.measured_position)
    np.testing.assert_array_equal(est.covariance, upd.measurement_covariance)
    np.testing.assert_array_equal(est.velocity, np.zeros(3))
    np.testing.assert_array_equal(est.velocity_covariance, np.diag([0.25, 0.25, 0.0]))
    horizontal = 0.25 * 4.0**2 + 0.01 * 4.0**3 / 3.0
    np.testing.assert_allclose(
        est.covariance_at(14.0),
        upd.measurement_covariance
        + np.diag([horizontal, horizontal, 0.0])
        + 0.002 * 4.0 * np.eye(3),
        rtol=1e-12,
    )
    np.testing.assert_array_equal(est.position_at(14.0), est.position)  # velocity 0
    motion = est._motion  # the 5-state prediction itself (the public API predicts one step)
    x = np.array([1.0, 2.0, 3.0, 0.4, -0.2])
    a = np.random.default_rng(35).normal(size=(5, 5))
    p = a @ a.T
    twice = motion.predict(*motion.predict(x, p, 3.0), 2.0)
    once = motion.predict(x, p, 5.0)
    np.testing.assert_allclose(twice[0], once[0], rtol=1e-12)
    np.testing.assert_allclose(twice[1], once[1], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(once[0], [3.0, 1.0, 3.0, 0.4, -0.2], rtol=1e-12)


def _reference_static_run(fixes: list[tuple[float, np.ndarray, np.ndarray]], q: float) -> list:
    """The static filter written out as before the motion models (random walk, Joseph form)."""
    x, p, t, out = fixes[0][1], fixes[0][2], fixes[0][0], []
    out.append((x, p))
    for stamp, z, r in fixes[1:]:
        p = p + np.eye(3) * q * (stamp - t)
        innovation = z - x
        s_mat = p + r
        gain = np.linalg.solve(s_mat, p).T
        ikh = np.eye(3) - gain
        x, p, t = x + gain @ innovation, ikh @ p @ ikh.T + gain @ r @ gain.T, stamp
        out.append((x, p))
    return out


def test_static_model_is_bit_identical_to_the_default_and_to_the_random_walk_filter() -> None:
    """``motion_model: static`` is the default, and its numbers are the random-walk filter's to
    the bit: positions, covariances, predictions, reasons (lock, gate, relock) and counters."""
    assert EstimatorSettings().motion_model == "static"
    common = {  # range + bearing: full covariances, where the arithmetic shows
        "noise_model": "range_bearing",
        "range_sigma_fraction": RANGE_SIGMA_FRACTION,
        "bearing_sigma_deg": BEARING_SIGMA_DEG,
        "process_noise_m2_s": 0.01,
        "lock_fixes": 2,
    }
    runs = []
    for settings in (
        EstimatorSettings(**common),
        EstimatorSettings(motion_model="static", **common),
    ):
        rng, est, run = np.random.default_rng(33), DockEstimator(settings), []
        for k in range(40):
            t = 2.0 * k
            target = TOWED_START + ([8.0, -5.0, 0.5] if 15 <= k < 19 else 0.0)  # off and back
            upd = est.update(_range_bearing_fix(rng, t, target), _at(t), t)
            run.append(
                (
                    upd.reason,
                    upd.category,
                    upd.measured_position,
                    upd.measurement_covariance,
                    est.position,
                    est.covariance,
                    est.position_at(t + 3.0),
                    est.covariance_at(t + 3.0),
                )
            )
        assert est.velocity is None and est.velocity_covariance is None
        runs.append((run, est.stats))
    (default, default_stats), (explicit, explicit_stats) = runs
    assert default_stats == explicit_stats and default_stats.relocks == 2
    for a, b in zip(default, explicit, strict=True):
        assert a[:2] == b[:2]
        for u, v in zip(a[2:], b[2:]):
            if u is None:
                assert v is None
            else:
                np.testing.assert_array_equal(u, v)  # NaN == NaN here, else bit for bit
    # every accepted update after the last relock equals the written-out filter started at it
    start = next(i for i, a in enumerate(default) if "relock 2" in a[0])
    tail = [(2.0 * i, a[2], a[3]) for i, a in enumerate(default) if i > start]
    assert all(a[1] == ACCEPTED for a in default[start + 1 :])
    reference = _reference_static_run(
        [(2.0 * start, default[start][4], default[start][5]), *tail], 0.01
    )
    for (x, p), a in zip(reference[1:], default[start + 1 :], strict=True):
        np.testing.assert_array_equal(x, a[4])
        np.testing.assert_array_equal(p, a[5])


def test_motion_model_settings_are_validated(tmp_path) -> None:
    """A negative acceleration noise, a zero velocity prior and an unknown model are
    ConfigErrors naming the file's key; the shipped file loads with the defaults."""
    from auv_dock_guidance.core.config import ConfigError, default_config_dir, load_node_settings

    shipped = (default_config_dir() / "nodes" / "dock_estimator.yaml").read_text()
    section = "dock_estimator.ros__parameters"
    for old, new, message in (
        ("acceleration_noise_m2_s3: 1.0e-4", "acceleration_noise_m2_s3: -1.0e-4", "must be >= 0"),
        ("velocity_prior_sigma_m_s: 1.0", "velocity_prior_sigma_m_s: 0.0", "must be > 0"),
        (
            "motion_model: static",
            "motion_model: towed",
            "expected one of static, constant_velocity",
        ),
    ):
        assert old in shipped
        path = tmp_path / "dock_estimator.yaml"
        path.write_text(shipped.replace(old, new))
        key = new.split(":")[0]
        with pytest.raises(ConfigError, match=rf"{section}\.{key}: {message}"):
            load_node_settings(path, section, (EstimatorSettings,), partial=True)
    (loaded,) = load_node_settings(
        default_config_dir() / "nodes" / "dock_estimator.yaml",
        section,
        (EstimatorSettings,),
        partial=True,
    )
    assert loaded.motion_model == "static" and loaded.acceleration_noise_m2_s3 == 1.0e-4
    assert loaded.velocity_prior_sigma_m_s == 1.0


def test_chi2_quantile_is_scipy_stats_to_the_bit() -> None:
    """The gate thresholds come from scipy.special (scipy.stats costs a second of start-up):
    the same numbers as ``scipy.stats.chi2.ppf`` for the probabilities and DoF the gates use."""
    from scipy.stats import chi2

    for p in (0.9, 0.99, 0.999, 0.9999, 0.5):
        for dof in range(1, 31):
            assert chi2_quantile(p, dof) == float(chi2.ppf(p, df=dof))
