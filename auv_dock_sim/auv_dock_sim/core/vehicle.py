"""The simulated vehicle: the 6-DoF model (:mod:`.six_dof`) driven by the thrusters
(:mod:`.thrusters`) through their first-order lag, integrated with RK4 (:mod:`.integrators`).

Plant state (17,): the 12 states of :mod:`.six_dof` followed by the five actual thrusts (N).

A control step is :func:`plant_rhs` under :func:`.integrators.rk4_step`, built once as a CasADi SX
function of the state, command, current, coefficients and step (:func:`plant_step_function`),
compiled to C in the background like the planner's functions
(:mod:`auv_dock_guidance.core.compiled`), and evaluated through its buffer, without converting
arguments on each call. It gives the numbers the Python code gives, to the bit: the SX graph holds
that code's operations in its order, and the compiled code performs them in that order too. A
vehicle made before the compiled step is ready uses the virtual machine's (docs/design.md §4).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import threading
from collections.abc import Callable, Sequence
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from auv_dock_guidance.core.compiled import Compilation, compile_derived

from .integrators import rk4_step
from .sim_params import SimVehicleParams
from .six_dof import SixDofCoefficients, six_dof_rhs
from .thrusters import N_THRUSTERS, ThrusterLayout

__all__ = [
    "PLANT_STATES",
    "SimulatedVehicle",
    "initial_plant_state",
    "nose_position",
    "plant_parameters",
    "plant_rhs",
    "plant_step_function",
]

PLANT_STATES = 12 + N_THRUSTERS
#: the thruster layout's numbers the plant uses (:meth:`.ThrusterLayout.wrench` and the lag)
_LAYOUT_PLANT_FIELDS = (
    "lateral_fore_x_m",
    "lateral_aft_x_m",
    "vertical_fore_x_m",
    "vertical_aft_x_m",
    "time_constant_s",
)


def plant_rhs(
    x: Sequence[float],
    command: Sequence[float],
    k: SixDofCoefficients,
    layout: ThrusterLayout,
    current: Sequence[float],
    cos: Callable[[Any], Any] = math.cos,
    sin: Callable[[Any], Any] = math.sin,
) -> list[float]:
    """d/dt of the plant state: (3-17) with tau = L_c T (3-16) and T_dot = (T_cmd - T) / tau_T."""
    thrusts = x[12:]
    tau = layout.wrench(thrusts)
    body = six_dof_rhs(x[:12], tau, k, current[0], current[1], current[2], cos, sin)
    inv_tau = 1.0 / layout.time_constant_s
    t0, t1, t2, t3, t4 = thrusts
    c0, c1, c2, c3, c4 = command
    body += (
        (c0 - t0) * inv_tau,
        (c1 - t1) * inv_tau,
        (c2 - t2) * inv_tau,
        (c3 - t3) * inv_tau,
        (c4 - t4) * inv_tau,
    )
    return body


def plant_parameters(k: SixDofCoefficients, layout: ThrusterLayout) -> list[float]:
    """The parameter vector of :func:`plant_step_function`: ``k``'s fields, then the layout's."""
    return [getattr(k, f.name) for f in dataclasses.fields(k)] + [
        getattr(layout, name) for name in _LAYOUT_PLANT_FIELDS
    ]


def plant_step_function(substeps: int) -> ca.Function:
    """``plant_step(x, command, current, parameters, h) -> x(t + h)``: ``substeps`` RK4 steps of
    :func:`plant_rhs` under the held command, as a CasADi SX function (one per process and
    ``substeps``; the vehicle's numbers are the argument :func:`plant_parameters`)."""
    with _BUILD_LOCK:  # campaign trials run in threads; building SX graphs is not thread-safe
        return _plant_step_function(substeps)


def _fastest_plant_step(substeps: int) -> ca.Function:
    """The compiled :func:`plant_step_function` if it is ready, else the function itself (the
    first call in a process starts compiling it, unless the cache has it)."""
    with _BUILD_LOCK:
        compilation = _plant_step_compilation(substeps)
        return compilation.result()[0] if compilation.ready() else _plant_step_function(substeps)


_BUILD_LOCK = threading.Lock()


@functools.cache
def _plant_step_compilation(substeps: int) -> Compilation:
    function = _plant_step_function(substeps)
    return compile_derived([function.name()], lambda: [function], key=function.serialize())


@functools.cache
def _plant_step_function(substeps: int) -> ca.Function:
    names = [f.name for f in dataclasses.fields(SixDofCoefficients)]
    x = ca.SX.sym("x", PLANT_STATES)
    command = ca.SX.sym("command", N_THRUSTERS)
    current = ca.SX.sym("current", 3)
    p = ca.SX.sym("parameters", len(names) + len(_LAYOUT_PLANT_FIELDS))
    h = ca.SX.sym("h")
    # the scalar code runs on SX entries as it does on floats
    entries: list[Any] = ca.vertsplit(p)
    k = SixDofCoefficients(**{name: entries[i] for i, name in enumerate(names)})
    # unused by the plant: its commands come saturated, the pitch hold is the allocation's
    layout = ThrusterLayout(
        **{name: entries[len(names) + i] for i, name in enumerate(_LAYOUT_PLANT_FIELDS)},
        max_thrust_n=(math.nan, math.nan, math.nan, math.nan, math.nan),
        pitch_stiffness_nm_rad=math.nan,
        pitch_damping_nm_s_rad=math.nan,
    )
    cmd: list[Any] = ca.vertsplit(command)
    cur: list[Any] = ca.vertsplit(current)

    def f(_t: float, s: Sequence[Any]) -> list[Any]:
        return plant_rhs(s, cmd, k, layout, cur, ca.cos, ca.sin)

    state: list[Any] = ca.vertsplit(x)
    dt: Any = h / substeps
    for _ in range(substeps):
        state = rk4_step(f, 0.0, state, dt)
    return ca.Function(
        "plant_step",
        [x, command, current, p, h],
        [ca.vertcat(*state)],
        ["x", "command", "current", "parameters", "h"],
        ["x_next"],
    )


class _PlantStep:
    """:func:`plant_step_function` evaluated through its buffer: arguments are copied into arrays
    it reads in place, so a call converts nothing (not picklable; a vehicle makes its own)."""

    __slots__ = ("_eval", "_buffer", "_x", "_command", "_current", "_parameters", "_h", "_out")

    def __init__(self, parameters: Sequence[float], substeps: int) -> None:
        self._buffer, self._eval = _fastest_plant_step(substeps).buffer()
        self._x, self._out = np.zeros(PLANT_STATES), np.zeros(PLANT_STATES)
        self._command, self._current = np.zeros(N_THRUSTERS), np.zeros(3)
        self._parameters, self._h = np.array(parameters, dtype=float), np.zeros(1)
        args = (self._x, self._command, self._current, self._parameters, self._h)
        # the memoryview gives its size too (the stubs' separate size argument is not accepted)
        for i, a in enumerate(args):
            self._buffer.set_arg(i, memoryview(a))  # type: ignore[call-arg]
        self._buffer.set_res(0, memoryview(self._out))  # type: ignore[call-arg]

    def __call__(
        self, x: Sequence[float], command: Sequence[float], current: Sequence[float], h: float
    ) -> list[float]:
        self._x[:] = x
        self._command[:] = command
        self._current[:] = current
        self._h[0] = h
        self._eval()
        return self._out.tolist()


class SimulatedVehicle:
    """A vehicle with fixed coefficients; :meth:`step` advances a plant state under a thruster
    command held constant over the step (zero-order hold, as a digital controller applies it).

    Parameters
    ----------
    params : 6-DoF coefficients (possibly perturbed).
    """

    def __init__(self, params: SimVehicleParams) -> None:
        self.params = params
        self.coefficients = SixDofCoefficients.from_params(params)
        self.layout = ThrusterLayout.from_params(params)
        self._steps: dict[int, _PlantStep] = {}  # by substeps, made at first use

    def __getstate__(self) -> dict[str, Any]:
        return {**self.__dict__, "_steps": {}}  # the buffers are remade where it is unpickled

    def rhs(
        self, x: Sequence[float], command: Sequence[float], current: Sequence[float]
    ) -> list[float]:
        """:func:`plant_rhs` with this vehicle's coefficients."""
        return plant_rhs(x, command, self.coefficients, self.layout, current)

    def step(
        self,
        t: float,
        x: Sequence[float],
        command: Sequence[float],
        current: Sequence[float],
        h: float,
        substeps: int = 1,
    ) -> list[float]:
        """The plant state ``h`` seconds later (``substeps`` RK4 steps of :func:`plant_rhs`), under
        the saturated thruster ``command`` (5 floats, N) and the current (3 floats, m/s in {n})."""
        step = self._steps.get(substeps)
        if step is None:
            parameters = plant_parameters(self.coefficients, self.layout)
            step = self._steps[substeps] = _PlantStep(parameters, substeps)
        return step(x, command, current, h)


def initial_plant_state(state7: NDArray[np.float64], thrusts: Sequence[float]) -> list[float]:
    """Plant state for a reduced-model state [x, y, z, psi, u, w, r] (level, no sway, no roll or
    pitch rate) with the thrusters already delivering ``thrusts``."""
    x, y, z, psi, u, w, r = (float(a) for a in state7)
    return [x, y, z, 0.0, 0.0, psi, u, 0.0, w, 0.0, 0.0, r, *map(float, thrusts)]


def nose_position(x: Sequence[float], nose_x_m: float) -> tuple[float, float, float]:
    """Position in {n} of the point ``nose_x_m`` ahead of the origin on the body x axis."""
    theta, psi = x[4], x[5]
    ct = math.cos(theta)
    return (
        x[0] + nose_x_m * ct * math.cos(psi),
        x[1] + nose_x_m * ct * math.sin(psi),
        x[2] - nose_x_m * math.sin(theta),
    )
