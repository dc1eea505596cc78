"""Compiled CasADi functions (core/compiled.py): the same numbers to the bit as CasADi's virtual
machine, a cache that compiles once, and a fallback to the virtual machine without a compiler."""

from __future__ import annotations

import dataclasses
import logging
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from auv_dock_guidance.core import compiled as compiled_module
from auv_dock_guidance.core.compiled import (
    CACHE_DIR_ENV,
    compile_derived,
    compiler_command,
)
from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.idvd import IdvdGenerator, IdvdSettings
from auv_dock_guidance.core.problem import DockingProblem


def _small() -> ca.Function:
    x = ca.SX.sym("x", 3)
    return ca.Function("small_fn", [x], [ca.sin(x[0]) * x[1] + x[2] ** 3 / (1 + x[0] ** 2)])


def _dense(value: ca.DM) -> np.ndarray:
    return np.array(ca.densify(value))


@pytest.mark.parametrize("scenario", ["s1", "s5"])
def test_compiled_idvd_pieces_equal_the_virtual_machine_to_the_bit(scenario: str) -> None:
    problem = DockingProblem.from_scenario(load_scenario(scenario))
    settings = IdvdSettings.load()
    fast = IdvdGenerator(settings)
    slow = IdvdGenerator(dataclasses.replace(settings, compile_functions=False))
    nlp_fast, nlp_slow = fast.nlp_for(problem), slow.nlp_for(problem)
    nlp_fast.wait_for_compilation()
    assert nlp_fast.compiled and not nlp_slow.compiled
    fg_fast, jac_fast = nlp_fast._fg, nlp_fast._jac_fg
    fg_slow, jac_slow = nlp_slow._fg, nlp_slow._jac_fg
    assert jac_fast.class_name() == "External" and jac_slow.class_name() == "SXFunction"
    plan_fast, plan_slow = fast.solve(problem), slow.solve(problem)
    assert plan_fast.cost == plan_slow.cost and plan_fast.iterations == plan_slow.iterations
    for name in ("z", "lam_g", "lam_x"):
        np.testing.assert_array_equal(
            getattr(plan_fast.warm_start, name), getattr(plan_slow.warm_start, name)
        )
    ws = plan_slow.warm_start
    p = nlp_slow.parameters(problem, ws.tau_scale, ws.checks)
    rng = np.random.default_rng(3)
    n_g = len(nlp_slow.lbg)
    for share in (0.0, 0.02, 0.3, 1.0):  # no, a few, many and all multipliers non-zero
        z = ws.z * (1.0 + 0.05 * rng.normal(size=ws.z.size))
        lam = rng.normal(size=n_g) * (rng.random(n_g) < share)
        for got, want in [*zip(fg_fast(z, p), fg_slow(z, p)), *zip(jac_fast(z, p), jac_slow(z, p))]:
            assert got.sparsity() == want.sparsity()
            np.testing.assert_array_equal(_dense(got), _dense(want))
        np.testing.assert_array_equal(
            _dense(nlp_fast._hessian(z, p, 0.7, lam)), _dense(nlp_slow._hessian(z, p, 0.7, lam))
        )


def test_a_prepared_ipopt_fallback_is_compiled_and_gives_the_virtual_machines_plans() -> None:
    """``prepare`` (an online planner's configure) has the IPOPT fallback's functions compiled too;
    a plan the fallback makes (one SQP iteration cannot converge), cold and warm (the dock moved
    1 m), is that of an uncompiled fallback to the bit."""
    problem = DockingProblem.from_scenario(load_scenario("s1"))
    settings = dataclasses.replace(IdvdSettings.load(), sqp_max_iterations=1, check_passes=0)
    fast = IdvdGenerator(settings)
    slow = IdvdGenerator(dataclasses.replace(settings, compile_functions=False))
    fast.prepare(problem, wait_for_compilation=True)
    slow.prepare(problem)
    for gen, kind in ((fast, "External"), (slow, "SXFunction")):
        problem_function, options = gen.nlp_for(problem)._ipopt_functions(True)
        for f in (problem_function, options["grad_f"], options["jac_g"], options["hess_lag"]):
            assert f.class_name() == kind
    cold = [gen.solve(problem) for gen in (fast, slow)]
    moved = problem.with_dock(problem.dock_position + np.array([1.0, 0.0, 0.0]))
    warm = [gen.solve(moved, warm_start=res) for gen, res in zip((fast, slow), cold)]
    for a, b in (cold, warm):
        assert "(ipopt; sqp returned Maximum_Iterations_Exceeded" in a.message and a.success
        assert (a.cost, a.iterations, a.message) == (b.cost, b.iterations, b.message)
        for name in ("z", "lam_g", "lam_x"):
            np.testing.assert_array_equal(getattr(a.warm_start, name), getattr(b.warm_start, name))


def test_a_structure_not_in_the_cache_solves_at_once_and_compiles_in_the_background(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path))
    problem = DockingProblem.from_scenario(load_scenario("s1"))
    gen = IdvdGenerator(IdvdSettings.load())
    nlp = gen.nlp_for(problem)
    assert not nlp.compiled  # compiling takes seconds; the solve does not wait for it
    first = gen.solve(problem)
    nlp.wait_for_compilation()
    assert nlp.compiled and len(list(tmp_path.glob("*.so"))) == 3 + len(nlp._hessian.functions)
    again = gen.solve(problem)
    assert (again.cost, again.iterations) == (first.cost, first.iterations)
    np.testing.assert_array_equal(again.x, first.x)
    # a new generator in this process (or another) loads the libraries at once
    assert IdvdGenerator(IdvdSettings.load()).nlp_for(problem).compiled


def test_the_cache_compiles_once(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path))
    f = _small()
    [first] = compile_derived(["small_fn"], lambda: [f], key="the small function").result()
    assert first.class_name() == "External"
    assert len(list(tmp_path.glob("small_fn-*.so"))) == 1

    def no_compiler(*args: object, **kwargs: object) -> None:
        raise AssertionError("a cached library was compiled again")

    monkeypatch.setattr(subprocess, "Popen", no_compiler)
    [again] = compile_derived(["small_fn"], lambda: [f], key="the small function").result()
    assert again.class_name() == "External"
    x = np.array([0.3, -1.2, 2.5])
    assert float(again(x)) == float(first(x)) == float(f(x))


def test_a_keyed_cache_hit_does_not_build_the_functions(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path))
    builds = []

    def build() -> list[ca.Function]:
        builds.append(1)
        return [_small()]

    first = compile_derived(["small_fn"], build, key="the small function, version 1")
    assert first.result()[0].class_name() == "External" and len(builds) == 1
    again = compile_derived(["small_fn"], build, key="the small function, version 1")
    assert again.ready() and again.result()[0].class_name() == "External"
    assert len(builds) == 1  # loaded by its key, never built
    other = compile_derived(["small_fn"], build, key="the small function, version 2")
    other.result()
    assert len(builds) == 2 and len(list(tmp_path.glob("small_fn-*.so"))) == 2


@pytest.mark.parametrize("cc", ["/nonexistent/cc", "false"])
def test_without_a_working_compiler_the_virtual_machine_evaluates(
    cc: str, monkeypatch: pytest.MonkeyPatch, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path))
    monkeypatch.setenv("CC", cc)
    f = _small()
    with caplog.at_level(logging.WARNING, logger=compiled_module.__name__):
        [same] = compile_derived(["small_fn"], lambda: [f], key="the small function").result()
    assert same is f
    assert "small_fn" in caplog.text and "virtual machine" in caplog.text
    assert not list(tmp_path.glob("*.so"))  # nothing half-written is left to be loaded


def test_optimisation_level_is_checked() -> None:
    assert "-O0" in compiler_command(0)
    with pytest.raises(ValueError, match="0-3"):
        compiler_command(4)
