"""Tests of the Monte Carlo campaigns (auv_dock_sim.campaigns, `auv-dock campaign`, `auv-dock
report`): draws inside the configured ranges and reproducible per trial index, resume after an
interruption without recomputation, a failing trial recorded and isolated, the same per-trial
results on 1 and 2 dask worker processes, and the CLI's JSON contract.

The runner tests fly real (short: a few S1 trials) plan + 6-DoF SITL runs; the in-process tests use
a LocalCluster of worker threads, the determinism test real worker processes."""

from __future__ import annotations

import json
import logging
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from auv_dock_guidance.cli import main
from auv_dock_guidance.core.config import ConfigError, load_scenario
from auv_dock_sim.campaigns import runner
from auv_dock_sim.campaigns.report import render_report, summarize
from auv_dock_sim.campaigns.runner import CampaignSpec, TrialStore, campaign_client, run_campaign
from auv_dock_sim.campaigns.sampling import (
    TESTS,
    CampaignConfig,
    apply_draw,
    draw_trial,
    load_campaign_config,
)

CONFIG_DIR = Path(__file__).resolve().parents[2] / "config"
SUMMARY_KEYS = {
    "test",
    "method",
    "trials",
    "docked",
    "success_rate",
    "failures",
    "J",
    "es_percent",
    "solve_time_s",
    "position_error_m",
    "heading_error_deg",
    "wall_time_s",
    "workers",
}
#: record fields a trial's draw determines (not wall times, not the worker's name)
RESULT_KEYS = (
    "id",
    "status",
    "docked",
    "message",
    "J",
    "es_percent",
    "position_error_m",
    "heading_error_deg",
    "draw",
)


@pytest.fixture(scope="module")
def config() -> CampaignConfig:
    return load_campaign_config()


@pytest.fixture(scope="module")
def threads_client() -> Any:
    """One in-process LocalCluster (a worker thread) for the runner tests of this module."""
    with campaign_client(1, processes=False) as client:
        yield client


def spec_for(
    test: str = "mc1",
    trials: int = 3,
    seed: int = 7,
    scenario: str = "s1",
    uncertainty: float = 0.1,
) -> CampaignSpec:
    return CampaignSpec(
        test=test,
        scenario=scenario,
        method="idvd",
        seed=seed,
        trials=trials,
        uncertainty=uncertainty,
    )


# --------------------------------------------------------------------------------------------------
# Sampling
# --------------------------------------------------------------------------------------------------


def test_shipped_ranges_are_the_thesis_ones(config: CampaignConfig) -> None:
    """Thesis 4.8.1-4.8.3: +-(5 m, 5 m, 2 m, 20 deg) on start / dock pose, cx = 0 and
    cy ~ U(0.2, 0.4) m/s, 10 % hydrodynamic uncertainty, 200 trials of S1."""
    assert (config.scenario, config.trials, config.uncertainty) == ("s1", 200, 0.1)
    for spread in (config.mc1.start, config.mc2.dock):
        assert spread is not None
        assert (spread.north_m, spread.east_m, spread.depth_m, spread.heading_deg) == (
            5.0,
            5.0,
            2.0,
            20.0,
        )
    c = config.mc3.current_m_s
    assert c is not None and (c.north.low, c.north.high, c.east.low, c.east.high) == (
        0.0,
        0.0,
        0.2,
        0.4,
    )


def test_draws_stay_in_the_ranges_cover_them_and_are_reproducible(config: CampaignConfig) -> None:
    n = 300
    for test in TESTS:
        draws = [draw_trial(config, test, 3, i) for i in range(n)]
        spec = config.test(test)
        start = np.array([d.start_offset for d in draws])
        dock = np.array([d.dock_offset for d in draws])
        for spread, offsets in ((spec.start, start), (spec.dock, dock)):
            if spread is None:
                assert not offsets.any()
                continue
            h = np.array(
                [spread.north_m, spread.east_m, spread.depth_m, math.radians(spread.heading_deg)]
            )
            assert np.all(np.abs(offsets) <= h)
            # uniform over the whole range: both ends reached within 5 %, mean near the centre
            assert np.all(offsets.max(axis=0) > 0.95 * h)
            assert np.all(offsets.min(axis=0) < -0.95 * h)
            assert np.all(np.abs(offsets.mean(axis=0)) < 0.15 * h)
        currents = [d.current for d in draws]
        if spec.current_m_s is None:
            assert all(c is None for c in currents)
        else:
            cx, cy = np.array(currents).T
            assert np.all(cx == 0.0) and np.all((0.2 <= cy) & (cy <= 0.4))
            assert cy.min() < 0.21 and cy.max() > 0.39
        assert all(d.uncertainty == 0.1 for d in draws)
        # per trial index, whatever was drawn before or in which order
        assert [draw_trial(config, test, 3, i) for i in reversed(range(n))][::-1] == draws
        assert draw_trial(config, test, 4, 0) != draws[0]
        assert len({d.sim_seed for d in draws}) == n


def test_apply_draw_perturbs_the_nominal_scenario(config: CampaignConfig) -> None:
    s1 = load_scenario("s1")
    for test in TESTS:
        draw = draw_trial(config, test, 0, 5)
        s = apply_draw(s1, draw)
        so, do = draw.start_offset, draw.dock_offset
        assert s.start.north_m == pytest.approx(s1.start.north_m + so[0])
        assert s.start.heading_rad == pytest.approx(s1.start.heading_rad + so[3])
        assert s.dock.depth_m == pytest.approx(s1.dock.depth_m + do[2])
        assert s.dock.heading_rad == pytest.approx(s1.dock.heading_rad + do[3])
        cx, cy = draw.current or (s1.current_north_m_s, s1.current_east_m_s)
        assert (s.current_north_m_s, s.current_east_m_s) == (cx, cy)
        assert s.start.surge_m_s == s1.start.surge_m_s and s.limits == s1.limits


@pytest.mark.parametrize(
    "edit, key, detail",
    [
        ("east: {low: 0.4, high: 0.2}", "campaign.mc3.current_m_s.east", "low (0.4) must be <="),
        (
            "east: {low: 0.2, high: 0.4, width: 1}",
            "campaign.mc3.current_m_s.east.width",
            "unknown key 'width'",
        ),
    ],
)
def test_campaign_file_errors_name_file_and_key(
    tmp_path: Path, edit: str, key: str, detail: str
) -> None:
    text = (CONFIG_DIR / "campaigns" / "mc.yaml").read_text()
    bad = tmp_path / "mc.yaml"
    bad.write_text(text.replace("east: {low: 0.2, high: 0.4}", edit))
    with pytest.raises(ConfigError) as err:
        load_campaign_config(bad)
    assert err.value.key == key and "mc.yaml" in str(err.value) and detail in err.value.detail


# --------------------------------------------------------------------------------------------------
# Runner
# --------------------------------------------------------------------------------------------------


def test_resume_after_an_interruption_recomputes_nothing(
    tmp_path: Path, config: CampaignConfig, threads_client: Any
) -> None:
    first = run_campaign(
        spec_for(trials=3), config, tmp_path, client=threads_client, progress=False
    )
    assert first.ran == 3 and [r["index"] for r in first.records] == [0, 1, 2]
    path = TrialStore(tmp_path).path
    before = path.read_bytes()
    assert before.count(b"\n") == 3
    with open(path, "ab") as fh:  # the interrupted write of a 4th trial
        fh.write(b'{"id": "mc1-00003", "index": 3, "sta')
    with pytest.raises(ConfigError, match="--resume"):
        run_campaign(spec_for(trials=5), config, tmp_path, client=threads_client, progress=False)
    with pytest.raises(ConfigError, match="seed"):
        run_campaign(
            spec_for(trials=5, seed=8),
            config,
            tmp_path,
            client=threads_client,
            resume=True,
            progress=False,
        )
    second = run_campaign(
        spec_for(trials=5), config, tmp_path, client=threads_client, resume=True, progress=False
    )
    assert second.ran == 2
    after = path.read_bytes()
    assert after.startswith(before)  # the three stored trials untouched, the cut line dropped
    lines = [json.loads(line) for line in after.splitlines()]
    assert sorted(r["index"] for r in lines) == [0, 1, 2, 3, 4]
    assert [r["id"] for r in second.records] == [f"mc1-{i:05d}" for i in range(5)]
    assert all(r["status"] == "ok" and r["docked"] for r in second.records), [
        r["message"] for r in second.records
    ]
    runs = json.loads((tmp_path / "campaign.json").read_text())["runs"]
    assert [r["trials_run"] for r in runs] == [3, 2]
    third = run_campaign(
        spec_for(trials=5), config, tmp_path, client=threads_client, resume=True, progress=False
    )
    assert third.ran == 0 and path.read_bytes() == after


def test_two_runs_never_write_to_one_campaign(tmp_path: Path, config: CampaignConfig) -> None:
    with runner._exclusive(tmp_path):  # another run holds the directory
        with pytest.raises(ConfigError, match="another campaign run"):
            run_campaign(spec_for(), config, tmp_path, resume=True, progress=False)
    assert not TrialStore(tmp_path).path.exists()


def _impossible_dock_scenario(tmp_path: Path) -> Path:
    """S1 with the station 0.5 m deep: MC2's +-2 m depth draws put some stations in the air."""
    text = (CONFIG_DIR / "scenarios" / "s1.yaml").read_text()
    assert "depth_m: 10, heading_deg: 225" in text
    path = tmp_path / "shallow.yaml"
    path.write_text(text.replace("depth_m: 10, heading_deg: 225", "depth_m: 0.5, heading_deg: 225"))
    return path


def test_a_failing_trial_is_recorded_and_isolated(
    tmp_path: Path, config: CampaignConfig, threads_client: Any
) -> None:
    scenario = _impossible_dock_scenario(tmp_path)
    depth = [draw_trial(config, "mc2", 0, i).dock_offset[2] for i in range(4)]
    assert any(d < -0.5 for d in depth) and any(d > 0.0 for d in depth)  # both kinds of trial
    spec = spec_for("mc2", trials=4, seed=0, scenario=str(scenario))
    out = run_campaign(spec, config, tmp_path / "c", client=threads_client, progress=False)
    assert out.ran == 4 and len(TrialStore(tmp_path / "c").load()) == 4
    for r, d in zip(out.records, depth):
        if d < -0.5:
            assert r["status"] == "error" and not r["docked"]
            assert r["error"]["type"] == "ValueError" and "above the surface" in r["message"]
            assert any("apply_draw" in line for line in r["error"]["traceback"])
        else:
            assert r["status"] == "ok" and r["J"] is not None and r["sitl"]["plan"]["success"]
    summary = summarize(out.records)
    raised = sum(d < -0.5 for d in depth)
    assert summary["errors"] == raised and len(summary["failures"]) >= raised
    assert {f["id"] for f in summary["failures"] if f["status"] == "error"} == {
        r["id"] for r in out.records if r["status"] == "error"
    }


def _results(records: list[dict[str, Any]]) -> list[tuple[Any, ...]]:
    timing = {"plan_solve_time_s", "loop_wall_time_s", "wall_time_s", "real_time_factor"}
    out = []
    for r in records:
        sitl = {k: v for k, v in r["sitl"].items() if k not in timing}
        sitl["plan"] = {k: v for k, v in sitl["plan"].items() if k != "solve_time_s"}
        out.append((*(r[k] for k in RESULT_KEYS), json.dumps(sitl, sort_keys=True)))
    return out


def test_two_worker_processes_give_the_one_worker_results(
    tmp_path: Path, config: CampaignConfig
) -> None:
    """Same seed -> the same trials, bit for bit, on 1 and 2 dask worker processes (each worker
    reuses its own generator; trials run in a different order and on different workers)."""
    spec = spec_for("mc1", trials=4, seed=11)
    runs = {}
    for workers in (1, 2):
        with campaign_client(workers) as client:
            runs[workers] = run_campaign(
                spec, config, tmp_path / f"w{workers}", client=client, progress=False
            )
            assert runs[workers].workers == workers
    assert len({r["worker"] for r in runs[2].records}) == 2
    assert _results(runs[1].records) == _results(runs[2].records)


# --------------------------------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------------------------------


def test_cli_campaign_all_and_report_json_contract(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "all"
    code = main(
        [
            "campaign",
            "--test",
            "all",
            "--trials",
            "1",
            "--seed",
            "5",
            "--workers",
            "1",
            "--out",
            str(out),
            "--json",
        ]
    )
    report = json.loads(capsys.readouterr().out)  # exactly one JSON object on stdout
    assert code == 0
    assert set(report["tests"]) == set(TESTS) and report["workers"] == 1
    for test, s in report["tests"].items():
        assert SUMMARY_KEYS <= set(s) and s["test"] == test and s["method"] == "idvd"
        assert s["trials"] == 1 and s["success_rate"] == s["docked"] / 1
        assert set(s["position_error_m"]) >= {"mean", "std", "max"}
        assert (out / test / "trials.jsonl").is_file()
        assert all(Path(p).is_file() for p in s["figures"])
    assert report["tests"]["mc1"]["docked"] == 1, report["tests"]["mc1"]["failures"]

    code = main(["report", str(out), "--json", "--out", str(tmp_path / "figs")])
    again = json.loads(capsys.readouterr().out)
    assert code == 0 and set(again["campaigns"]) == set(TESTS)
    for test in TESTS:
        a, b = report["tests"][test], again["campaigns"][test]
        for key in ("trials", "docked", "J", "es_percent", "heading_error_deg", "failures"):
            assert a[key] == b[key], key
    assert (tmp_path / "figs" / "summary.png").stat().st_size > 10_000
    rendered, written = render_report(out / "mc2", figures=False)
    assert rendered["test"] == "mc2" and written == []


def test_cli_report_of_an_mcap_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    recording = tmp_path / "run.mcap"
    monkeypatch.setitem(sys.modules, "auv_dock_sim.recording", None)  # not importable
    assert main(["report", str(recording)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "run.mcap" in err

    calls: list[tuple[Any, ...]] = []
    from auv_dock_sim.commands import report as report_command

    monkeypatch.setattr(
        report_command,
        "report_main",
        lambda path, out_dir, as_json: calls.append((path, out_dir, as_json)) or 0,
    )
    assert main(["report", str(recording), "--json"]) == 0
    assert calls == [(recording, None, True)]


def test_cli_campaign_on_an_existing_scheduler(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--scheduler tcp://...: the trials run on that cluster's worker (here a thread of this
    process, so the records carry this pid), no local cluster is started."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=False,
        protocol="tcp",
        dashboard_address=None,
        scheduler_kwargs={"dashboard_address": ":0"},
        silence_logs=logging.ERROR,
    ) as cluster:
        assert cluster.scheduler_address.startswith("tcp://")
        code = main(
            [
                "campaign",
                "--test",
                "mc3",
                "--trials",
                "2",
                "--scheduler",
                cluster.scheduler_address,
                "--out",
                str(tmp_path),
                "--json",
                "--no-figures",
            ]
        )
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["workers"] == 1 and (report["trials"], report["ran"]) == (2, 2)
    records = TrialStore(tmp_path).load()
    assert {r["worker"].rsplit(":", 1)[1] for r in records} == {str(os.getpid())}


def test_campaigns_import_no_ros() -> None:
    """No ROS in the campaign package (pure Python + numpy + dask), checked in a fresh
    interpreter."""
    code = (
        "import sys, auv_dock_sim.campaigns.runner, auv_dock_sim.campaigns.report, "
        "auv_dock_sim.campaigns.figures, auv_dock_sim.commands.campaign; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'rclpy' "
        "or m.split('.')[0].endswith('_msgs')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert out.stdout.strip() == "[]"


def test_cli_campaign_bad_input_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["campaign", "--test", "mc1", "--scenario", "nope", "--out", str(tmp_path)]) == 2
    assert "nope" in capsys.readouterr().err
    with pytest.raises(SystemExit) as stop:
        main(["campaign", "--test", "mc4"])
    assert stop.value.code == 2
    with pytest.raises(SystemExit) as stop:
        main(["campaign", "--test", "mc1", "--workers", "2", "--scheduler", "tcp://h:1"])
    assert stop.value.code == 2
    assert main(["report", str(tmp_path)]) == 2  # no trials.jsonl in or below it
