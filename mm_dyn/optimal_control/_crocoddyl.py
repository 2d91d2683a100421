"""Lazy import of Crocoddyl with an install hint."""

from __future__ import annotations

from ..exceptions import MmDynError


class CrocoddylUnavailableError(MmDynError, ModuleNotFoundError):
    """Crocoddyl is not installed (``pip install crocoddyl``, a dependency of mm-dyn)."""


def require_crocoddyl():
    """The ``crocoddyl`` module, or :class:`CrocoddylUnavailableError` with the install command."""
    try:
        import crocoddyl
    except ImportError as exc:
        raise CrocoddylUnavailableError("mm_dyn.optimal_control needs Crocoddyl >= 3.2: pip install crocoddyl") from exc
    return crocoddyl
