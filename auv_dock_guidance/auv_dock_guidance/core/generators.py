"""Trajectory generators by name: the one place that maps ``--method`` words to generator objects.

A generator has ``nlp_for(problem)`` (build or fetch its NLP, so callers can time the build apart
from the solve), ``prepare(problem)`` (build all a first solve and its fallback need, for online
planners) and ``solve(problem, warm_start=None) -> TrajectoryResult``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal, Protocol, get_args

from .config import check_value
from .problem import DockingProblem
from .result import TrajectoryResult


class Generator(Protocol):
    """What every trajectory generator provides."""

    def nlp_for(self, problem: DockingProblem) -> Any:
        """Build (on first use) or fetch the NLP of ``problem``'s structure and return it."""
        ...

    def prepare(self, problem: DockingProblem) -> None:
        """Build everything a first solve of ``problem``'s structure and a failed solve's fallback
        need (NLPs, solvers, an initial-guess generator's), so a planner's first plan and a
        failed plan's retry wait for no build."""
        ...

    def solve(
        self, problem: DockingProblem, warm_start: TrajectoryResult | None = None
    ) -> TrajectoryResult: ...


#: A ``--method`` word (settings fields of this type are validated against it).
MethodName = Literal["idvd", "lgl", "cgl", "lgr-hp"]
METHODS: tuple[str, ...] = get_args(MethodName)


def make_generator(
    method: str, config_dir: Path | None = None, *, nodes: int | None = None, **options: Any
) -> Generator:
    """The generator called ``method`` with settings from ``config_dir`` (default config/).

    ``nodes`` overrides the configured node count; ``options`` are method-specific overrides
    (pseudospectral methods: ``tolerance``, ``mesh_iterations``, ``guess``; None = configured).
    Raises ValueError for an unknown method or an option the method does not take, and
    ConfigError (naming ``--nodes``, ``--tolerance``, ...) for a value outside the range of the
    setting it overrides.
    """
    if method == "idvd":
        from .idvd import IdvdGenerator, IdvdSettings

        if options:
            raise ValueError(f"idvd takes no options {sorted(options)}")
        if nodes is not None:
            check_value(IdvdSettings, "nodes_fixed_time", nodes, key="--nodes")
        return IdvdGenerator(IdvdSettings.load(config_dir), nodes=nodes)
    if method in ("lgl", "cgl", "lgr-hp"):
        from .pseudospectral import PseudospectralGenerator, PseudospectralSettings

        unknown = set(options) - {"tolerance", "mesh_iterations", "guess"}
        if unknown:
            raise ValueError(f"{method} takes no options {sorted(unknown)}")
        overridden = {"tolerance": "hp_tolerance", "mesh_iterations": "hp_max_mesh_iterations"}
        if method != "lgr-hp":  # its mesh adapts: the generator ignores nodes
            overridden["nodes"] = f"{method}_nodes"
        for option, value in {**options, "nodes": nodes}.items():
            if value is not None and option in overridden:
                check_value(
                    PseudospectralSettings,
                    overridden[option],
                    value,
                    key="--" + option.replace("_", "-"),
                )
        return PseudospectralGenerator(
            method,
            PseudospectralSettings.load(config_dir),
            nodes=nodes,
            config_dir=config_dir,
            **options,
        )
    raise ValueError(f"unknown method {method!r}; known: {', '.join(METHODS)}")
