"""``mm_dyn.controllers`` in a source checkout.

The controllers' source folder is the repository's top-level ``controllers/``; an
installation maps it to ``mm_dyn.controllers`` (``[tool.setuptools.package-dir]`` in
pyproject.toml, as ``urdf/`` becomes ``mm_dyn.urdf``). Code that imports ``mm_dyn``
from the checkout itself instead of the installation (the test suite run from the
repository root, ``python -m mm_dyn.cli`` there, a notebook next to the sources) finds
no ``mm_dyn/controllers`` folder. :func:`install` then adds a finder for that one
name, which loads the package from ``controllers/``; an installed ``mm_dyn`` has the
folder and needs none.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import sys
from pathlib import Path

_NAME = "mm_dyn.controllers"


class _ControllersFinder(importlib.abc.MetaPathFinder):
    """Finds ``mm_dyn.controllers`` (and only it) in the checkout's ``controllers/`` folder."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder

    def find_spec(self, fullname, path=None, target=None) -> importlib.machinery.ModuleSpec | None:
        if fullname != _NAME:
            return None  # its submodules are found through the package's __path__, as usual
        return importlib.util.spec_from_file_location(
            fullname, self.folder / "__init__.py", submodule_search_locations=[str(self.folder)]
        )


def install(package_dir: Path) -> None:
    """Add the finder when ``package_dir`` (mm_dyn's folder) sits in a checkout without ``mm_dyn/controllers``."""
    folder = package_dir.parent / "controllers"
    if (package_dir / "controllers").is_dir() or not (folder / "__init__.py").is_file():
        return
    if not any(isinstance(f, _ControllersFinder) for f in sys.meta_path):
        sys.meta_path.append(_ControllersFinder(folder))
