"""Smoke tests of `auv-dock plan`: JSON contract, exit statuses, one-line errors, the plot; and the
command composed from the sub-commands each package registers (entry points)."""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import math
import shutil
import subprocess
import sys
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest
import yaml

from auv_dock_guidance.cli import (
    COMMAND_GROUP,
    HELP_ORDER,
    build_parser,
    installed_commands,
    main,
    ordered_commands,
)

REQUIRED_KEYS = {
    "scenario",
    "method",
    "success",
    "status",
    "J",
    "es_percent",
    "tf_s",
    "solve_time_s",
    "iterations",
    "n_decision_variables",
    "max_violation",
    "terminal_error",
}


def _run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, dict]:
    code = main(["plan", *argv, "--json"])
    out = capsys.readouterr().out
    return code, json.loads(out)  # fails unless stdout is exactly one JSON document


def test_plan_s1_json_contract(capsys: pytest.CaptureFixture[str]) -> None:
    code, report = _run_json(capsys, "--scenario", "S1", "--repeat", "2")
    assert code == 0
    assert REQUIRED_KEYS <= report.keys()
    assert report["scenario"] == "s1" and report["method"] == "idvd" and report["success"]
    assert report["n_decision_variables"] == 7
    assert set(report["max_violation"]) >= {"thrust_n", "yaw_rate_deg_s", "nfz_m"}
    assert set(report["terminal_error"]) == {
        "position_m",
        "heading_deg",
        "surge_m_s",
        "heave_m_s",
        "yaw_rate_deg_s",
    }
    assert len(report["solve_times_s"]) == 2
    assert math.isclose(report["es_percent"], 100 * (1 - math.sqrt(report["J_energy"])))
    assert report["tf_s"] == pytest.approx(120.0)
    assert report["terminal_error"]["position_m"] < 0.05
    assert report["terminal_error"]["heading_deg"] < 0.5


def test_plan_nodes_option_changes_grid(capsys: pytest.CaptureFixture[str]) -> None:
    code, report = _run_json(capsys, "--scenario", "s1", "--nodes", "30")
    assert code == 0 and report["n_nodes"] == 30


def test_plan_table_and_plot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "plan.png"
    assert main(["plan", "--scenario", "s1", "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "J energy (4-9)" in out and "terminal error" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_user_scenario_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    root = Path(__file__).resolve().parents[2] / "config"
    data = yaml.safe_load((root / "scenarios" / "s1.yaml").read_text())
    data.update(
        name="mine",
        vehicle=str(root / "vehicles" / "flinders_auv.yaml"),
        station=str(root / "stations" / "funnel_default.yaml"),
    )
    data["start"]["north_m"] = 60.0
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump(data))
    code, report = _run_json(capsys, "--scenario-file", str(path))
    assert code == 0 and report["scenario"] == "mine"


@pytest.mark.parametrize(
    "mutate, key",
    [
        (lambda d: d["start"].update(heading_deg="north"), "start.heading_deg"),
        (
            lambda d: d["no_fly_zones"].append(
                {"north_m": 50, "east_m": 50, "depth_m": 5, "radius_m": 2.0}
            ),
            "no_fly_zones[0]",
        ),
        (lambda d: d.update(colour="red"), "colour"),
    ],
)
def test_bad_scenario_exit_2_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], mutate, key: str
) -> None:
    root = Path(__file__).resolve().parents[2] / "config"
    data = yaml.safe_load((root / "scenarios" / "s1.yaml").read_text())
    mutate(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    for name in ("vehicles", "stations"):
        shutil.copytree(root / name, tmp_path / name)
    code = main(["plan", "--scenario-file", str(path), "--config-dir", str(tmp_path)])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "bad.yaml" in lines[0] and key in lines[0]


def test_unknown_scenario_and_bad_arguments_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--scenario", "s99"]) == 2
    err = capsys.readouterr().err
    assert "s99" in err and "Traceback" not in err
    for argv in (
        ["plan", "--scenario", "s1", "--nodes", "0"],
        ["plan", "--scenario", "s1", "--method", "nope"],
        ["plan"],
    ):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2


def test_solver_failure_exit_1(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """An arrival time far too short for the thrust bounds cannot be met: status 1."""
    root = Path(__file__).resolve().parents[2] / "config"
    data = yaml.safe_load((root / "scenarios" / "s1.yaml").read_text())
    data["arrival"]["time_s"] = 10
    for name in ("vehicles", "stations", "generators"):
        shutil.copytree(root / name, tmp_path / name)
    path = tmp_path / "fast.yaml"
    path.write_text(yaml.safe_dump(data))
    code, report = _run_json(capsys, "--scenario-file", str(path), "--config-dir", str(tmp_path))
    assert code == 1 and report["success"] is False


def test_console_script_prints_one_json_object() -> None:
    exe = Path(sys.executable).with_name("auv-dock")
    proc = subprocess.run(
        [str(exe), "plan", "--scenario", "s1", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["success"] is True


# --- the command composed from both packages' entry points (auv_dock_guidance/cli.py) ----------

GUIDANCE_COMMANDS = {"plan", "compare"}
SIM_COMMANDS = {"demo", "sitl", "campaign", "report", "replay", "recover"}


def _registered(distribution: str) -> dict[str, EntryPoint]:
    eps = importlib.metadata.distribution(distribution).entry_points.select(group=COMMAND_GROUP)
    return {ep.name: ep for ep in eps}


def _subcommands(parser: argparse.ArgumentParser) -> list[str]:
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return list(sub.choices)


def test_each_package_registers_its_own_commands() -> None:
    for distribution, names in (
        ("auv_dock_guidance", GUIDANCE_COMMANDS),
        ("auv_dock_sim", SIM_COMMANDS),
    ):
        registered = _registered(distribution)
        assert set(registered) == names, distribution
        for name, ep in registered.items():
            register = ep.load()
            assert callable(register) and register.__name__ == "register"
            assert register.__module__ == f"{distribution}.commands.{name}"


def test_installed_commands_in_the_stable_help_order() -> None:
    assert [ep.name for ep in installed_commands()] == list(HELP_ORDER)
    assert _subcommands(build_parser()) == list(HELP_ORDER)
    assert set(HELP_ORDER) == GUIDANCE_COMMANDS | SIM_COMMANDS


def test_guidance_commands_alone_make_the_command() -> None:
    parser = build_parser(_registered("auv_dock_guidance").values())
    assert _subcommands(parser) == ["plan", "compare"]  # help order, not registration order
    with pytest.raises(SystemExit) as exit_info:
        parser.parse_args(["sitl", "--scenario", "s1"])
    assert exit_info.value.code == 2


def test_unknown_commands_follow_by_name_and_a_clash_is_an_error() -> None:
    group = COMMAND_GROUP
    extra = [
        EntryPoint("zeta", "pkg.z:register", group),
        EntryPoint("alpha", "pkg.a:register", group),
    ]
    mine = list(_registered("auv_dock_guidance").values())
    names = [ep.name for ep in ordered_commands([*extra, *mine, *mine])]  # a duplicate is one
    assert names == ["plan", "compare", "alpha", "zeta"]
    clash = EntryPoint("plan", "pkg.p:register", group)
    with pytest.raises(RuntimeError, match="'plan' is registered twice"):
        ordered_commands([*mine, clash])


def test_plan_and_compare_run_without_the_simulator(tmp_path: Path) -> None:
    """What a guidance-only install runs: auv_dock_sim made unimportable in a fresh interpreter,
    the command built from auv_dock_guidance's entry points alone, plan (with its figure) and
    compare solved."""
    code = (
        "import json, sys\n"
        "sys.modules['auv_dock_sim'] = None  # any import of the simulator fails\n"
        "from importlib.metadata import distribution\n"
        "from auv_dock_guidance import cli\n"
        f"eps = distribution('auv_dock_guidance').entry_points.select(group={COMMAND_GROUP!r})\n"
        "def run(*argv):\n"
        "    args = cli.build_parser(eps).parse_args(argv)\n"
        "    return args.handler(args)\n"
        f"plot = {str(tmp_path / 'plan.png')!r}\n"
        "assert run('plan', '--scenario', 's1', '--json', '--plot', plot) == 0\n"
        "assert run('compare', '--scenario', 's1', '--methods', 'idvd', 'lgl', '--nodes', '20',"
        " '--json') == 0\n"
        "print(json.dumps(sorted(name for name, module in sys.modules.items()\n"
        "                        if name.startswith('auv_dock') and module is not None)))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=False
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    modules = json.loads(proc.stdout.strip().rsplit("\n", 1)[-1])
    assert {"auv_dock_guidance.commands.compare", "auv_dock_guidance.plots"} <= set(modules)
    assert not [m for m in modules if m.startswith("auv_dock_sim")]
    assert (tmp_path / "plan.png").stat().st_size > 0
