"""Index sets as slices where they allow it: basic indexing, no gather, on paths that run per stage."""

from __future__ import annotations

import numpy as np


def index_or_slice(indices, *, strided: bool = False) -> slice | np.ndarray:
    """``indices`` as a slice when they are consecutive (or, with ``strided``, evenly spaced and
    increasing), else as an int array.

    Selecting with the slice gives the same values as with the array (a view instead of a
    copy, so a caller that needs a copy's memory layout copies it).
    """
    idx = np.asarray(indices, dtype=int).ravel()
    if idx.size == 0:
        return idx
    step = int(idx[1] - idx[0]) if strided and idx.size > 1 else 1
    if step > 0 and np.array_equal(idx, idx[0] + step * np.arange(idx.size)):
        return slice(int(idx[0]), int(idx[-1]) + 1, step if step != 1 else None)
    return idx
