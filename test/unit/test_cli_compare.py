"""Smoke tests of the pseudospectral side of the CLI: `auv-dock plan --method lgl|cgl|lgr-hp`
(JSON keys of issue #3, misplaced options, the costate figure) and `auv-dock compare`."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from auv_dock_guidance.cli import main

PS_KEYS = {"costate_check", "hamiltonian", "mesh", "n_nlp_variables", "guess"}


def _json(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, dict]:
    code = main([*argv, "--json"])
    return code, json.loads(capsys.readouterr().out)


def test_plan_lgr_hp_json_keys(capsys: pytest.CaptureFixture[str]) -> None:
    code, report = _json(
        capsys,
        "plan",
        "--scenario",
        "s1",
        "--method",
        "lgr-hp",
        "--tolerance",
        "1e-5",
        "--mesh-iterations",
        "6",
    )
    assert code == 0 and report["success"] and report["method"] == "lgr-hp"
    assert PS_KEYS <= report.keys()
    assert {"spatial_costates", "hamiltonian", "control_law", "passed"} <= set(
        report["costate_check"]
    )
    assert report["costate_check"]["hamiltonian"]["equation"] == "(3-50)"
    assert set(report["hamiltonian"]) >= {"mean", "max_dev"}
    mesh = report["mesh"]
    assert {"intervals", "degrees", "iterations"} <= mesh.keys()
    assert len(mesh["degrees"]) == mesh["intervals"] and 1 <= mesh["iterations"] <= 6
    assert report["n_nlp_variables"] == report["n_decision_variables"] > 100
    assert report["J"] == pytest.approx(0.2060, abs=5e-4)
    assert report["guess"] == "idvd"


def test_plan_lgl_straight_guess_nodes_and_costate_plot(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    png = tmp_path / "lgl.png"
    code, report = _json(
        capsys,
        "plan",
        "--scenario",
        "s1",
        "--method",
        "lgl",
        "--nodes",
        "20",
        "--guess",
        "straight",
        "--plot",
        str(png),
    )
    assert code == 0 and report["guess"] == "straight"
    assert report["n_nodes"] == 21 and report["mesh"]["intervals"] == 1
    costates = Path(report["plot_costates"])
    assert costates == tmp_path / "lgl_costates.png"
    for path in (png, costates):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "--scenario", "s1", "--method", "idvd", "--guess", "straight"],
        ["plan", "--scenario", "s1", "--method", "lgl", "--tolerance", "1e-4"],
        ["plan", "--scenario", "s1", "--method", "lgr-hp", "--nodes", "30"],
        ["compare", "--scenario", "s1", "--methods", "idvd", "lgl", "--mesh-iterations", "3"],
    ],
)
def test_misplaced_options_exit_2_one_line(
    capsys: pytest.CaptureFixture[str], argv: list[str]
) -> None:
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.strip().splitlines()) == 1


def test_bad_tolerance_is_an_argument_error() -> None:
    with pytest.raises(SystemExit) as exc:
        main(["plan", "--scenario", "s1", "--method", "lgr-hp", "--tolerance", "-1"])
    assert exc.value.code == 2


def test_compare_json_and_table(capsys: pytest.CaptureFixture[str]) -> None:
    code, report = _json(
        capsys, "compare", "--scenario", "s1", "--methods", "idvd", "lgl", "cgl", "--nodes", "25"
    )
    assert code == 0 and report["scenario"] == "s1"
    rows = {r["method"]: r for r in report["rows"]}
    assert set(rows) == {"idvd", "lgl", "cgl"}
    assert rows["lgl"]["nodes"] == 26 and rows["idvd"]["nodes"] == 50
    for row in rows.values():
        assert {"J", "solve_time_s", "es_percent", "max_violation", "terminal_error_m"} <= set(row)
    assert "costate_check" in rows["lgl"] and "costate_check" not in rows["idvd"]
    assert rows["lgl"]["J"] < rows["idvd"]["J"]
    assert main(["compare", "--scenario", "s1", "--methods", "lgl", "--nodes", "15"]) == 0
    out = capsys.readouterr().out
    assert "method" in out and "lgl" in out and "ES %" in out and "checks" in out
