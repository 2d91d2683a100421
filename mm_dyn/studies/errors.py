"""Exceptions of :mod:`mm_dyn.studies` (all :class:`~mm_dyn.exceptions.MmDynError`)."""

from __future__ import annotations

from collections.abc import Sequence

from ..exceptions import MmDynError


class StudySpecError(MmDynError, ValueError):
    """A study description with a bad entry, found before any run starts.

    Attributes:
        key: Where in the description, e.g. ``"conditions[1].parameter"``.
        value: The value that was given.
        expected: What would be valid (the options, or the range).
    """

    def __init__(self, key: str, value: object, expected: str | Sequence[str]) -> None:
        self.key = key
        self.value = value
        if not isinstance(expected, str):
            expected = "one of " + ", ".join(repr(o) for o in expected)
        self.expected = expected
        super().__init__(f"study description: {key} = {value!r} is invalid: expected {expected}")


class StudyMismatchError(MmDynError):
    """Stored records belong to a different study than the one asked to resume or extend.

    Attributes:
        path: The output directory.
        differences: Top-level keys of the description that differ.
    """

    def __init__(self, path: object, differences: Sequence[str]) -> None:
        self.path = path
        self.differences = tuple(differences)
        super().__init__(
            f"the records in {str(path)!r} were made by another study (differs in {', '.join(self.differences)}); "
            "only 'samples' may change between runs of one study: use a new output directory"
        )


class MissingDependencyError(MmDynError, ImportError):
    """An optional dependency of the studies is not installed.

    Attributes:
        module: The missing module.
    """

    def __init__(self, module: str) -> None:
        self.module = module
        super().__init__(
            f"mm_dyn.studies needs {module!r}, which is not installed: pip install 'mm-dyn[studies]' "
            "(dask[distributed], pandas, pyarrow)"
        )


def require(module: str):
    """Import an optional dependency, or raise :class:`MissingDependencyError` with the install hint."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(module) from exc


__all__ = ["MissingDependencyError", "StudyMismatchError", "StudySpecError", "require"]
