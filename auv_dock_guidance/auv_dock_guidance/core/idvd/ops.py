"""One formula for numbers and for the NLP: the numpy and CasADi operations IDVD's formulas use.

The reference functions, the speed factor and the inverse dynamics are written once against an
``ops`` argument, :class:`Num` (numpy: the dense checks and the sampler of a result) or
:class:`Sym` (CasADi SX: the NLP's constraints and cost), so the plan a result reports is the
plan the NLP optimised.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray


class Num:
    """numpy operations mirroring the CasADi ones of :class:`Sym`."""

    atan2 = staticmethod(np.arctan2)
    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)

    @staticmethod
    def const(a: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(a, dtype=float)

    @staticmethod
    def vec(items: list[Any]) -> Any:
        return np.array(items, dtype=float)

    @staticmethod
    def stack(rows: list[Any]) -> Any:
        """The rows side by side as columns, a scalar row repeated."""
        out = np.empty((*np.shape(rows[0]), len(rows)))
        for k, row in enumerate(rows):
            out[..., k] = row
        return out


class Sym:
    """CasADi operations."""

    atan2 = staticmethod(ca.atan2)
    cos = staticmethod(ca.cos)
    sin = staticmethod(ca.sin)

    @staticmethod
    def const(a: Any) -> Any:
        return a if isinstance(a, ca.SX) else ca.DM(np.asarray(a, dtype=float))

    @staticmethod
    def vec(items: list[Any]) -> Any:
        return ca.vertcat(*items)

    @staticmethod
    def stack(rows: list[Any]) -> Any:
        return ca.horzcat(*rows)
