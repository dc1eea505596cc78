"""A CasADi function called through one reusable :class:`casadi.FunctionBuffer`.

``function(**args)`` converts every input to a ``DM`` and every output back, and checks out a
memory object per call: for IDVD's SQP solver that is ~0.2 ms a call, 5 % of a warm replan.
The buffer evaluates the same function on the numpy arrays' memory directly, so the numbers are
the same to the bit; only the conversions go.
"""

from __future__ import annotations

import threading
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

#: stats that a function's memory accumulates (calls and times of its parts)
_COUNTERS = ("n_call_", "t_wall_", "t_proc_")


class BufferedFunction:
    """Calls of a CasADi function with dense inputs and outputs, through one buffer.

    One buffer is one memory object, so calls are serialised (a lock); the outputs of each call are
    fresh arrays.
    """

    def __init__(self, function: ca.Function) -> None:
        n_in, n_out = function.n_in(), function.n_out()
        for i in range(n_in):
            if not function.sparsity_in(i).is_dense():
                raise ValueError(f"{function.name()}: input {function.name_in(i)} is sparse")
        for i in range(n_out):
            if not function.sparsity_out(i).is_dense():
                raise ValueError(f"{function.name()}: output {function.name_out(i)} is sparse")
        self.function = function
        self._names_in = function.name_in()
        self._names_out = function.name_out()
        self._sizes_in = [function.nnz_in(i) for i in range(n_in)]
        self._sizes_out = [function.nnz_out(i) for i in range(n_out)]
        self._defaults = [function.default_in(i) for i in range(n_in)]
        self._buffer, self._evaluate = function.buffer()
        self._lock = threading.Lock()
        self._counted: dict[str, float] = {}  # the memory's counters after the last call

    def __call__(
        self, *positional: ArrayLike, **args: ArrayLike
    ) -> tuple[dict[str, NDArray[np.float64]], dict[str, Any]]:
        """The outputs by name (flat arrays) for the inputs in order or by name (as
        ``function(...)``: an input left out takes its default, a scalar fills its input), and
        the call's stats (``{}`` if the function keeps none, as sqpmethod when its line search
        gives up)."""
        if len(positional) > len(self._names_in):
            raise ValueError(f"{self.function.name()}: {len(positional)} inputs given")
        args = {**dict(zip(self._names_in, positional)), **args}
        unknown = set(args) - set(self._names_in)
        if unknown:
            raise ValueError(f"{self.function.name()}: no input {', '.join(sorted(unknown))}")
        inputs = []
        for name, size, default in zip(self._names_in, self._sizes_in, self._defaults):
            value = np.ascontiguousarray(args.get(name, default), dtype=float).ravel()
            if value.size == 1 and size != 1:
                value = np.full(size, value[0])
            if value.size != size:
                raise ValueError(
                    f"{self.function.name()}: input {name} has {value.size} values, not {size}"
                )
            inputs.append(value)
        outputs = [np.empty(size) for size in self._sizes_out]
        with self._lock:
            for i, value in enumerate(inputs):
                self._buffer.set_arg(i, memoryview(value))  # type: ignore[call-arg]
            for i, value in enumerate(outputs):
                self._buffer.set_res(i, memoryview(value))  # type: ignore[call-arg]
            self._evaluate()  # a solver's failure is in its stats, as with error_on_fail off
            try:
                stats = dict(self._buffer.stats())
            except RuntimeError:
                stats = {}
            # the buffer's memory keeps counting calls and times over its calls: this call's
            for key, value in stats.items():
                if key.startswith(_COUNTERS) and isinstance(value, (int, float)):
                    stats[key] = value - self._counted.get(key, 0)
                    self._counted[key] = value
        return dict(zip(self._names_out, outputs)), stats
