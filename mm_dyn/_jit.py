"""Optional numba compilation of the small scalar kernels between Pinocchio calls.

The configuration-dependent dynamics path (casters, steered wheels) spends most of its time in
NumPy glue around Pinocchio's C++ calls: many operations on arrays of a dozen entries, each
costing about a microsecond of Python overhead. With numba installed (``pip install
"mm-dyn[fast]"``) that glue runs as compiled kernels; without it the NumPy code runs, with the
same results to rounding. Set ``MM_DYN_NO_JIT=1`` to use the NumPy code with numba installed.
"""

from __future__ import annotations

import os

try:  # optional: the NumPy path is used without it
    import numba as _numba
except ImportError:  # pragma: no cover - exercised where numba is absent
    _numba = None

#: Whether the compiled kernels are used (numba importable and ``MM_DYN_NO_JIT`` unset, empty or ``0``).
KERNELS_AVAILABLE: bool = _numba is not None and os.environ.get("MM_DYN_NO_JIT", "") in ("", "0")


def njit(fn):
    """``numba.njit(cache=True)`` of ``fn`` where the kernels are available, else ``fn`` unchanged.

    Call sites check :data:`KERNELS_AVAILABLE` and keep their NumPy code as the fallback: a kernel
    written as scalar loops is slow in plain Python.
    """
    if not KERNELS_AVAILABLE:
        return fn
    return _numba.njit(cache=True)(fn)


__all__ = ["KERNELS_AVAILABLE", "njit"]
