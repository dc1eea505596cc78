"""The NLP solvers CasADi ships, on IDVD's and the pseudospectral methods' NLPs (thesis 6.3.2).

    .venv/bin/python bench/bench_solvers.py [--scenarios s1 s2 s3 s4] [--repeat 3]

For each scenario and method the generator's own first NLP is captured (IDVD: the cold start's
first pass, its check points placed from the guess; LGL and CGL: the NLP on their grid, started
from the IDVD plan) and solved from that same start by each solver. The table prints the
iterations, the median wall time of ``--repeat`` solves (one if it takes over 1 s; the solver
built beforehand), the objective reached and its gap to the best objective a feasible solve
reached on that NLP (%), the largest bound or constraint violation, and the solver's own success
flag. A solver that cannot run says why. SNOPT and KNITRO need licences and are not run; fatrop
needs a staged (optimal-control) NLP and is tried on the pseudospectral ones only.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import sys
import time
from collections.abc import Callable, Iterator
from typing import Any

import casadi as ca
import numpy as np

from auv_dock_guidance.core.config import load_scenario
from auv_dock_guidance.core.idvd import IdvdGenerator, IdvdSettings
from auv_dock_guidance.core.idvd import generator as idvd_generator
from auv_dock_guidance.core.problem import DockingProblem
from auv_dock_guidance.core.pseudospectral import transcription
from auv_dock_guidance.core.pseudospectral.generator import (
    PseudospectralGenerator,
    PseudospectralSettings,
)

QUIET: dict[str, Any] = {"print_time": False}
SQP_QUIET = {
    **QUIET,
    "print_header": False,
    "print_iteration": False,
    "print_status": False,
    "error_on_fail": False,
}


#: why a solver cannot run, by a piece of its error message
KNOWN_ERRORS = {
    "'neig' not defined": "needs a linear solver with inertia (HSL MA27), not in the wheels",
    "libcasadi_linsol_ma27": "needs HSL MA27, not in the wheels",
    "Structure detection error": "no stage structure: a global collocation couples all nodes",
    "Sparsity.from_file": "no stage structure: a global collocation couples all nodes",
}


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Silence the C++ solvers' own output (qpOASES prints a banner on every instance)."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(saved, 1)
            os.close(saved)


def blocksqp(nlp: Any, tol: float) -> Any:
    """The blocksqp solver of ``nlp``, to tolerance ``tol`` (optimality and feasibility)."""
    opts = {
        **QUIET,
        "print_header": False,
        "print_iteration": False,
        "linsol": "mumps",  # its default, MA27, is not in the wheels
        "opttol": tol,
        "nlinfeastol": tol,
        "max_iter": 200,
    }
    return ca.nlpsol("s", "blocksqp", nlp._nlp, opts)


def idvd_solvers(nlp: Any) -> dict[str, Callable[[], Any]]:
    """IDVD's NLP: its own SQP (DAQP, compiled active Hessian), the same SQP with other QP
    solvers and CasADi's own exact Hessian, IPOPT and blocksqp."""
    tol = nlp.settings.sqp_tolerance
    sqp = {**SQP_QUIET, "max_iter_ls": 10, "tol_pr": tol, "tol_du": tol, "max_iter": 200}
    sqp_exact = {**sqp, "convexify_strategy": "eigen-clip"}
    return {
        "sqpmethod+daqp (default)": lambda: nlp.solver("sqp", warm=False),
        "sqpmethod+qpoases": lambda: ca.nlpsol(
            "s",
            "sqpmethod",
            nlp._nlp,
            {**sqp_exact, "qpsol": "qpoases", "qpsol_options": {"printLevel": "none"}},
        ),
        "sqpmethod+qrqp": lambda: ca.nlpsol(
            "s",
            "sqpmethod",
            nlp._nlp,
            {
                **sqp_exact,
                "qpsol": "qrqp",
                "qpsol_options": {
                    "print_iter": False,
                    "max_iter": 200,  # S3 ran for minutes without it
                    "print_header": False,
                    "error_on_fail": False,
                },
            },
        ),
        "ipopt (fallback)": lambda: nlp.solver("ipopt", warm=False),
        "blocksqp": lambda: blocksqp(nlp, tol),
    }


def ps_solvers(nlp: Any) -> dict[str, Callable[[], Any]]:
    """A pseudospectral NLP: IPOPT (the default), SQP with OSQP, fatrop, blocksqp.

    SQP with qrqp is not run on these: on S1's LGL and CGL NLPs it took 128-134 iterations and 6 s
    to stop 330 % above the optimum, infeasible.
    """
    sqp = {
        **SQP_QUIET,
        "max_iter": 200,
        "tol_pr": 1e-8,
        "tol_du": 1e-8,
        "max_iter_ls": 10,
        "convexify_strategy": "eigen-clip",
    }
    return {
        "ipopt (default)": lambda: nlp.solver,
        "sqpmethod+osqp": lambda: ca.nlpsol(
            "s",
            "sqpmethod",
            nlp._nlp,
            {
                **sqp,
                "qpsol": "osqp",
                "qpsol_options": {"osqp": {"verbose": False}, "error_on_fail": False},
            },
        ),
        "fatrop": lambda: ca.nlpsol(
            "s",
            "fatrop",
            nlp._nlp,
            {
                **QUIET,
                "structure_detection": "auto",
                "equality": (np.asarray(nlp.lbg) == np.asarray(nlp.ubg)).tolist(),
                "fatrop": {"print_level": 0, "tol": 1e-8},
            },
        ),
        "blocksqp": lambda: blocksqp(nlp, 1e-8),
    }


def capture_idvd(problem: DockingProblem) -> tuple[Any, dict[str, Any]]:
    """IDVD's NLP and the arguments of its cold start's first solve."""
    gen = IdvdGenerator(IdvdSettings.load())
    gen.prepare(problem, wait_for_compilation=True)
    seen: list[tuple[Any, dict[str, Any]]] = []
    original = idvd_generator.IdvdGenerator._run_solvers

    def record(self: Any, nlp: Any, args: dict[str, Any], retry: Any = None) -> Any:
        seen.append((nlp, dict(args)))
        return original(self, nlp, args, retry)

    idvd_generator.IdvdGenerator._run_solvers = record  # type: ignore[method-assign]
    try:
        gen.solve(problem)
    finally:
        idvd_generator.IdvdGenerator._run_solvers = original  # type: ignore[method-assign]
    return seen[0]


def capture_ps(problem: DockingProblem, method: str) -> tuple[Any, dict[str, Any]]:
    """A global pseudospectral method's NLP and the arguments of its first (cold) solve."""
    seen: list[tuple[Any, dict[str, Any]]] = []
    original = transcription.PsNlp.solver

    class Recording:
        def __init__(self, nlp: Any) -> None:
            self.nlp, self.real = nlp, original.fget(nlp)  # type: ignore[attr-defined]

        def __call__(self, **args: Any) -> Any:
            seen.append((self.nlp, dict(args)))
            return self.real(**args)

        def stats(self) -> Any:
            return self.real.stats()

    def solver(self: Any) -> Any:
        return Recording(self)

    transcription.PsNlp.solver = property(solver)  # type: ignore[method-assign,assignment]
    try:
        PseudospectralGenerator(method, PseudospectralSettings.load()).solve(problem)
    finally:
        transcription.PsNlp.solver = original  # type: ignore[method-assign]
    return seen[0]


def violation(nlp: Any, args: dict[str, Any], x: np.ndarray, g: np.ndarray) -> float:
    lbx, ubx = np.broadcast_to(args["lbx"], x.shape), np.broadcast_to(args["ubx"], x.shape)
    out = max(np.max(lbx - x, initial=0.0), np.max(x - ubx, initial=0.0))
    if g.size:
        out = max(out, np.max(nlp.lbg - g, initial=0.0), np.max(g - nlp.ubg, initial=0.0))
    return float(out)


def run(nlp: Any, args: dict[str, Any], make: Callable[[], Any], repeat: int) -> dict[str, Any]:
    try:
        with quiet_stdout():
            solver = make()
        times, out = [], None
        for _ in range(repeat):
            with quiet_stdout():
                start = time.perf_counter()
                out = solver(**args)
                times.append(time.perf_counter() - start)
            if times[-1] > 1.0:  # slow enough to time once
                break
        stats = solver.stats()
    except RuntimeError as err:
        text = str(err)
        for needle, reason in KNOWN_ERRORS.items():
            if needle in text:
                return {"error": reason}
        return {"error": text.strip().splitlines()[-1][:90]}
    x = np.asarray(out["x"], dtype=float).ravel()
    g = np.asarray(out["g"], dtype=float).ravel()
    f = float(out["f"])
    if not (np.all(np.isfinite(x)) and np.isfinite(f)):
        return {"error": "non-finite point"}
    return {
        "iterations": int(stats.get("iter_count", -1)),
        "ms": 1e3 * statistics.median(times),
        "f": f,
        "violation": violation(nlp, args, x, g),
        "success": bool(stats.get("success", False)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenarios", nargs="+", default=["s1", "s2", "s3", "s4"])
    parser.add_argument("--methods", nargs="+", default=["idvd", "lgl", "cgl"])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    header = (
        f"{'scenario':8s} {'method':6s} {'solver':26s} {'iter':>5s} {'ms':>9s} {'objective':>12s} "
        f"{'gap %':>8s} {'violation':>9s} {'ok':>3s}"
    )
    print(header)
    print("-" * len(header))
    for name in args.scenarios:
        problem = DockingProblem.from_scenario(load_scenario(name))
        for method in args.methods:
            nlp, solve_args = (
                capture_idvd(problem) if method == "idvd" else capture_ps(problem, method)
            )
            solvers = idvd_solvers(nlp) if method == "idvd" else ps_solvers(nlp)
            rows = {
                label: run(nlp, solve_args, make, args.repeat) for label, make in solvers.items()
            }
            feasible = [r["f"] for r in rows.values() if "f" in r and r["violation"] < 1e-6]
            best = min(feasible) if feasible else float("nan")
            for label, r in rows.items():
                if "error" in r:
                    print(f"{name:8s} {method:6s} {label:26s} raised: {r['error']}")
                    continue
                gap = 100.0 * (r["f"] - best) / abs(best) if best == best else float("nan")
                print(
                    f"{name:8s} {method:6s} {label:26s} {r['iterations']:5d} {r['ms']:9.1f} "
                    f"{r['f']:12.6f} {gap:8.3f} {r['violation']:9.1e} "
                    f"{'yes' if r['success'] else 'no':>3s}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
