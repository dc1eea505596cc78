"""Every `auv-dock` command survives garbage arguments: exit status 2, one line on stderr naming
what is wrong, no traceback (the console script in a subprocess, as a user meets it)."""

from __future__ import annotations

import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml

from auv_dock_guidance.core.config import default_config_dir, read_yaml, yaml_load
from auv_dock_sim import recording

AUV_DOCK = Path(sys.executable).parent / "auv-dock"
CONFIG = default_config_dir()


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Inputs the cases refer to by ``{name}``: broken and out-of-range scenario files, a valid
    empty recording, a non-MCAP file, a binary file."""
    root = tmp_path_factory.mktemp("garbage")
    s1 = (CONFIG / "scenarios" / "s1.yaml").read_text(encoding="utf-8")
    vehicle = CONFIG / "vehicles" / "flinders_auv.yaml"
    out = {
        "broken": root / "broken.yaml",
        "binary": root / "binary.yaml",
        "huge_thrust": root / "huge_thrust.yaml",
        "huge_dock": root / "huge_dock.yaml",
        "empty_mcap": root / "empty.mcap",
        "not_mcap": root / "not.mcap",
        "campaign_file": root / "campaign.yaml",
        "bad_online": root / "bad_online.yaml",
        "dir": root,
    }
    out["broken"].write_text("name: s1\nstart: {north_m: [\n", encoding="utf-8")
    out["binary"].write_bytes(b"\x00\xff\xfe binary")
    own_vehicle = s1.replace("vehicle: flinders_auv", f"vehicle: {vehicle}")
    out["huge_thrust"].write_text(
        own_vehicle.replace("surge_thrust_n: 20", "surge_thrust_n: 1.0e+308"), encoding="utf-8"
    )
    out["huge_dock"].write_text(
        own_vehicle.replace("north_m: 150", "north_m: 1.0e+308"), encoding="utf-8"
    )
    assert all("1.0e+308" in out[k].read_text() for k in ("huge_thrust", "huge_dock"))
    out["bad_online"].write_text(
        own_vehicle + "online: {usbl: {period_s: 1.0, dropout: 1.5}}\n", encoding="utf-8"
    )
    with recording.McapWriter(out["empty_mcap"]):
        pass
    out["not_mcap"].write_text("not an MCAP file\n", encoding="utf-8")
    campaign = read_yaml(CONFIG / "campaigns" / "mc.yaml")
    campaign["campaign"]["mc3"]["current_m_s"]["east"]["high"] = 1.0e5
    out["campaign_file"].write_text(yaml.safe_dump(campaign), encoding="utf-8")
    written = yaml_load(out["campaign_file"].read_text())["campaign"]["mc3"]
    assert written["current_m_s"]["east"]["high"] == 1.0e5
    return out


#: (id, arguments with {file} placeholders, words the one line must contain)
CASES: list[tuple[str, list[str], tuple[str, ...]]] = [
    ("plan-no-scenario", ["plan", "--scenario", "nonexistent"], ("nonexistent", "available")),
    ("plan-missing-file", ["plan", "--scenario-file", "/nonexistent/x.yaml"], ("file not found",)),
    ("plan-directory", ["plan", "--scenario-file", "{dir}"], ("cannot read file",)),
    ("plan-binary", ["plan", "--scenario-file", "{binary}"], ("cannot read file",)),
    ("plan-broken-yaml", ["plan", "--scenario-file", "{broken}"], ("YAML syntax error", "line")),
    (
        "plan-huge-thrust",
        ["plan", "--scenario-file", "{huge_thrust}"],
        ("limits.surge_thrust_n", "1e+308", "(0, 10000] N"),
    ),
    (
        "plan-huge-dock",
        ["plan", "--scenario-file", "{huge_dock}", "--method", "lgl"],
        ("dock.north_m", "1e+308", "[-100000, 100000] m"),
    ),
    ("plan-nodes-word", ["plan", "--scenario", "s1", "--nodes", "many"], ("--nodes", "'many'")),
    (
        "plan-nodes-huge",
        ["plan", "--scenario", "s1", "--nodes", "99999999"],
        ("--nodes", "<= 5000"),
    ),
    (
        "plan-lgl-nodes",
        ["plan", "--scenario", "s1", "--method", "lgl", "--nodes", "2"],
        ("--nodes", ">= 3"),
    ),
    (
        "plan-tolerance",
        ["plan", "--scenario", "s1", "--method", "lgr-hp", "--tolerance", "5"],
        ("--tolerance", "< 1"),
    ),
    (
        "plan-tolerance-nan",
        ["plan", "--scenario", "s1", "--method", "lgr-hp", "--tolerance", "nan"],
        ("--tolerance", "nan"),
    ),
    ("plan-method", ["plan", "--scenario", "s1", "--method", "magic"], ("--method", "magic")),
    ("plan-plot-format", ["plan", "--scenario", "s1", "--plot", "out.xyz"], ("--plot", ".png")),
    (
        "plan-config-dir",
        ["plan", "--scenario", "s1", "--config-dir", "/nonexistent"],
        ("/nonexistent",),
    ),
    ("plan-unknown-option", ["plan", "--scenario", "s1", "--speed", "3"], ("--speed",)),
    ("sitl-uncertainty", ["sitl", "--scenario", "s1", "--uncertainty", "1.5"], ("[0, 1)",)),
    ("sitl-seed", ["sitl", "--scenario", "s1", "--seed", "-1"], ("--seed",)),
    ("sitl-plot-format", ["sitl", "--scenario", "s1", "--plot", "run"], ("--plot",)),
    ("sitl-huge", ["sitl", "--scenario-file", "{huge_thrust}"], ("limits.surge_thrust_n",)),
    ("compare-nodes", ["compare", "--scenario", "s1", "--nodes", "0"], ("--nodes",)),
    ("compare-nodes-huge", ["compare", "--scenario", "s1", "--nodes", "100000"], ("--nodes",)),
    ("compare-methods", ["compare", "--scenario", "s1", "--methods", "magic"], ("magic",)),
    ("campaign-test", ["campaign", "--test", "mc9", "--trials", "2"], ("mc9",)),
    ("campaign-trials", ["campaign", "--test", "mc1", "--trials", "zero"], ("--trials",)),
    (
        "campaign-scheduler",
        ["campaign", "--test", "mc1", "--trials", "2", "--scheduler", "here"],
        ("--scheduler",),
    ),
    (
        "campaign-file",
        [
            "campaign",
            "--test",
            "mc3",
            "--trials",
            "2",
            "--workers",
            "1",
            "--campaign-file",
            "{campaign_file}",
        ],
        ("campaign.mc3.current_m_s.east.high", "[-10, 10] m/s"),
    ),
    (
        "campaign-out",
        ["campaign", "--test", "mc1", "--trials", "2", "--workers", "1", "--out", "/proc/not-here"],
        ("/proc/not-here",),
    ),
    ("report-missing", ["report", "/nonexistent/run.mcap"], ("/nonexistent/run.mcap",)),
    ("report-not-mcap", ["report", "{not_mcap}"], ("not a readable MCAP file",)),
    ("report-out", ["report", "{empty_mcap}", "--out", "/proc/not-here"], ("/proc/not-here",)),
    ("replay-missing", ["replay", "/nonexistent/run.mcap"], ("/nonexistent/run.mcap",)),
    ("replay-not-mcap", ["replay", "{not_mcap}"], ("not a readable MCAP file",)),
    ("replay-rate", ["replay", "{empty_mcap}", "--rate", "-2"], ("--rate",)),
    (
        "replay-rate-huge",
        ["replay", "{empty_mcap}", "--rate", "1e308", "--start-delay", "0"],
        ("rate", "1e+308"),
    ),
    ("replay-delay", ["replay", "{empty_mcap}", "--start-delay", "nan"], ("--start-delay",)),
    ("demo-scenario", ["demo", "--scenario", "nonexistent"], ("nonexistent",)),
    ("demo-huge", ["demo", "--scenario", "{huge_dock}"], ("dock.north_m", "1e+308")),
    ("demo-rtf", ["demo", "--real-time-factor", "-1"], ("--real-time-factor",)),
    ("demo-online", ["demo", "--scenario-file", "{bad_online}"], ("online.usbl.dropout", "1.5")),
    (
        "campaign-online",
        ["campaign", "--test", "online", "--scenario-file", "{bad_online}"],
        ("bad_online.yaml", "online.usbl.dropout"),
    ),
    ("demo-seed", ["demo", "--seed", "1.5"], ("--seed",)),
    ("no-command", ["fly"], ("fly",)),
]


def _run(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(AUV_DOCK), *args], capture_output=True, text=True, timeout=120, cwd=CONFIG.parent
    )


@pytest.fixture(scope="module")
def runs(files: dict[str, Path]) -> dict[str, subprocess.CompletedProcess]:
    """Every case's command, four at a time (each is mostly interpreter start-up)."""
    with ThreadPoolExecutor(max_workers=4) as pool:
        futures = {i: pool.submit(_run, [a.format(**files) for a in argv]) for i, argv, _ in CASES}
        return {i: f.result() for i, f in futures.items()}


@pytest.mark.parametrize(("case", "words"), [pytest.param(i, w, id=i) for i, _, w in CASES])
def test_garbage_arguments_exit_2_with_one_line(
    runs: dict[str, subprocess.CompletedProcess], case: str, words: tuple[str, ...]
) -> None:
    run = runs[case]
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    assert run.returncode == 2, (run.returncode, run.stderr[-2000:])
    assert "Traceback" not in run.stderr, run.stderr
    assert len(lines) == 1, run.stderr
    assert "error:" in lines[0]
    for word in words:
        assert word in lines[0], lines[0]
