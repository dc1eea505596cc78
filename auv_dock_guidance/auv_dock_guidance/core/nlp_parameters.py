"""Named layouts of NLP parameter vectors, shared by the IDVD and pseudospectral transcriptions.

Both generators pass every datum that changes between re-plans (start, dock, current, limits,
weights, zones, ...) to their CasADi NLP as one parameter vector p, so one NLP per problem
structure serves all re-solves. A :class:`ParameterLayout` names the blocks of p in order: a
transcription reads ``p[layout["pf"]]`` or ``p[layout.index("tf")]`` rather than an offset such as
``p[9 + 5]``, and :meth:`ParameterLayout.pack` builds p from named values, checking every block's
size, so the order is written down once.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class ParameterLayout:
    """The blocks of a parameter vector, in order: (name, rows, width), each block rows * width
    entries (a vector has rows = 1; a matrix, e.g. one row per no-fly zone, is stored row-major).

    Examples
    --------
    >>> layout = ParameterLayout.of(pf=3, tf=1, zones=(2, 4))
    >>> layout["pf"], layout.index("tf"), layout.row("zones", 1), layout.size
    (slice(0, 3, None), 3, slice(8, 12, None), 12)
    """

    blocks: tuple[tuple[str, int, int], ...]
    size: int = field(init=False)
    _slices: Mapping[str, slice[int, int, None]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        slices: dict[str, slice[int, int, None]] = {}
        start = 0
        for name, rows, width in self.blocks:
            if name in slices:
                raise ValueError(f"parameter block {name!r} appears twice")
            if rows < 0 or width < 1:
                raise ValueError(f"parameter block {name!r}: {rows} rows of width {width}")
            slices[name] = slice(start, start + rows * width)
            start += rows * width
        object.__setattr__(self, "size", start)
        object.__setattr__(self, "_slices", slices)

    @classmethod
    def of(cls, **blocks: int | tuple[int, int]) -> ParameterLayout:
        """A layout from keyword blocks in order: ``name=n`` (n entries) or
        ``name=(rows, width)``."""
        return cls(
            tuple((name, *((1, n) if isinstance(n, int) else n)) for name, n in blocks.items())
        )

    def __getitem__(self, name: str) -> slice[int, int, None]:
        """The slice of block ``name`` in the parameter vector."""
        try:
            return self._slices[name]
        except KeyError:
            raise KeyError(
                f"no parameter block {name!r}; blocks: {', '.join(self._slices)}"
            ) from None

    def slices(self) -> dict[str, slice[int, int, None]]:
        """{name: slice} of every block, in order."""
        return dict(self._slices)

    def index(self, name: str, k: int = 0) -> int:
        """The position of entry ``k`` of block ``name`` (a scalar block's only entry by
        default)."""
        block = self[name]
        if not 0 <= k < block.stop - block.start:
            raise IndexError(
                f"parameter block {name!r} has {block.stop - block.start} entries, not an entry {k}"
            )
        return block.start + k

    def row(self, name: str, i: int) -> slice[int, int, None]:
        """The slice of row ``i`` of the matrix block ``name``."""
        _, rows, width = next(b for b in self.blocks if b[0] == name)
        if not 0 <= i < rows:
            raise IndexError(f"parameter block {name!r} has {rows} rows, not a row {i}")
        start = self[name].start + i * width
        return slice(start, start + width)

    def pack(self, **values: Any) -> NDArray[np.float64]:
        """The parameter vector from one value per block (numbers, sequences or arrays; a matrix
        block as rows x width or flat, row-major). Raises ValueError for a missing or unknown
        block or a value of the wrong size."""
        missing = [name for name, _, _ in self.blocks if name not in values]
        unknown = [name for name in values if name not in self._slices]
        if missing or unknown:
            raise ValueError(f"parameter blocks missing: {missing}, unknown: {unknown}")
        parts = []
        for name, rows, width in self.blocks:
            part = np.asarray(values[name], dtype=float).ravel()
            if part.size != rows * width:
                raise ValueError(
                    f"parameter block {name!r}: {part.size} values for {rows * width} entries"
                )
            parts.append(part)
        return np.concatenate(parts) if parts else np.zeros(0)
