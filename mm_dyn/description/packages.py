"""Finding ROS packages without ROS: ``$(find pkg)`` and ``package://pkg/...``.

A ROS package is a directory holding a ``package.xml``; its name is the
``<name>`` in that file. :class:`PackageIndex` looks for packages, in order, in

1. the given ``package_dirs`` (each a package itself, or a directory crawled
   for packages below it, as ``rospack`` crawls ``ROS_PACKAGE_PATH``);
2. the package that holds the description file (its nearest parent directory
   with a ``package.xml``) and that package's sibling packages (a workspace's
   ``src`` directory);
3. the directories of ``ROS_PACKAGE_PATH`` (ROS 1), crawled the same way;
4. ``share/<pkg>`` under each prefix of ``AMENT_PREFIX_PATH`` (ROS 2).

A ``package://pkg/rest`` URI resolves to ``<package dir>/rest``. For
compatibility with Pinocchio's own rule (which ``package_dirs`` followed before
xacro support), a URI also resolves to ``<dir>/pkg/rest`` for a search
directory ``dir`` when that file exists, even without a ``package.xml``
(example-robot-data names its directory ``example-robot-data`` and its package
``example_robot_data``).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote, urlparse

from ..exceptions import InvalidArgumentError, PackageNotFoundError

#: Directories below a search directory that are crawled for packages (rospack crawls without limit).
CRAWL_DEPTH = 4
#: Files that stop the crawl below a directory (catkin, colcon and ament conventions).
_IGNORE_MARKERS = ("CATKIN_IGNORE", "COLCON_IGNORE", "AMENT_IGNORE")


def package_name(directory: Path) -> str:
    """The ``<name>`` of ``directory/package.xml`` (the directory's name if the file has none or is unreadable)."""
    try:
        name = ET.parse(directory / "package.xml").getroot().findtext("name")
    except (ET.ParseError, OSError):
        name = None
    return name.strip() if name and name.strip() else directory.name


def _crawl(root: Path, depth: int) -> Iterator[Path]:
    """Package directories at or below ``root`` (a package's subdirectories are not searched)."""
    if not root.is_dir():
        return
    if (root / "package.xml").is_file():
        yield root
        return
    if depth <= 0 or any((root / m).exists() for m in _IGNORE_MARKERS):
        return
    try:
        children = sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    except OSError:
        return
    for child in children:
        yield from _crawl(child, depth - 1)


def enclosing_package(path: Path) -> Path | None:
    """The nearest directory at or above ``path``'s directory that holds a ``package.xml``."""
    for parent in [path.parent, *path.parent.parents]:
        if (parent / "package.xml").is_file():
            return parent
    return None


def _split_env(value: str | None) -> list[str]:
    return [p for p in (value or "").split(os.pathsep) if p]


@dataclass
class PackageIndex:
    """Where the ROS packages of a description are looked for (see the module docstring for the order).

    Attributes:
        package_dirs: Directories given by the user.
        source: The description file (its own package and the packages beside it are searched).
        environ: The environment read for ``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH``
            (default: ``os.environ``).
    """

    package_dirs: Sequence[str | os.PathLike] = ()
    source: Path | None = None
    environ: Mapping[str, str] | None = None
    _found: dict[str, Path] = field(default_factory=dict, init=False, repr=False)
    _pending: Iterator[tuple[Path, int]] | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if isinstance(self.package_dirs, str | os.PathLike):
            self.package_dirs = [self.package_dirs]
        dirs = []
        for d in self.package_dirs or ():
            if not isinstance(d, str | os.PathLike):
                raise InvalidArgumentError("package_dirs", self.package_dirs, "a list of directory paths")
            dirs.append(Path(d).expanduser().absolute())  # absolute, so an error names what was searched
        self.package_dirs = tuple(dirs)
        env = os.environ if self.environ is None else self.environ
        self._ros_path = [Path(p) for p in _split_env(env.get("ROS_PACKAGE_PATH"))]
        self._ament = [Path(p) / "share" for p in _split_env(env.get("AMENT_PREFIX_PATH"))]
        own = enclosing_package(self.source.resolve()) if self.source is not None else None
        self._own = [own, own.parent] if own is not None else []
        # Pinocchio's rule, <dir>/<pkg>/<rest>, as package_dirs and the file's directory were searched before
        here = [self.source.resolve().parent] if self.source is not None else []
        self._compat = list(dict.fromkeys([*self.package_dirs, *here, *self._own[1:], *self._ros_path]))

    @property
    def searched(self) -> tuple[str, ...]:
        """The search directories in order, as strings (for error messages)."""
        dirs = [*self.package_dirs, *self._own, *self._compat, *self._ros_path, *self._ament]
        return tuple(dict.fromkeys(str(d) for d in dirs))

    def _roots(self) -> Iterator[tuple[Path, int]]:
        for d in self.package_dirs:
            yield d, CRAWL_DEPTH
        if self._own:
            yield self._own[0], 0
            yield self._own[1], 1
        for d in self._ros_path:
            yield d, CRAWL_DEPTH
        for d in self._ament:
            yield d, 1

    def _crawl_next(self) -> bool:
        """Crawl the next search directory (in order, so the first package found keeps a name); False when done."""
        if self._pending is None:
            self._pending = self._roots()
        try:
            root, depth = next(self._pending)
        except StopIteration:
            return False
        for pkg in _crawl(root, depth):
            self._found.setdefault(package_name(pkg), pkg.resolve())
        return True

    def _lookup(self, package: str) -> Path | None:
        while package not in self._found and self._crawl_next():
            pass
        return self._found.get(package)

    def packages(self) -> dict[str, Path]:
        """Every package found, {name: directory}; the first one found keeps a name (each directory crawled once)."""
        while self._crawl_next():
            pass
        return dict(self._found)

    def find(self, package: str) -> Path:
        """The directory of ``package`` (what ``$(find package)`` gives).

        Raises:
            PackageNotFoundError: no such package in the search directories (they are listed).
        """
        if not isinstance(package, str) or not package.strip():
            raise InvalidArgumentError("package", package, "a ROS package name")
        path = self._lookup(package)
        if path is None:
            for root in self._compat:  # a directory named after the package
                if (root / package).is_dir():
                    return (root / package).resolve()
            known = sorted(self.packages())
            absent = [str(d) for d in self.package_dirs if not d.is_dir()]
            note = f"; package_dirs that are not directories: {', '.join(absent)}" if absent else ""
            raise PackageNotFoundError(
                self.source,
                package,
                self.searched,
                f"ROS package {package!r} not found (packages found: {', '.join(known) or 'none'}){note}",
            )
        return path

    def resolve(self, uri: str, base: Path | None = None) -> tuple[Path | None, str]:
        """The file a mesh ``filename`` names: ``package://``, ``file://``, absolute or relative to ``base``.

        Returns:
            (the existing file or None, a sentence saying where it was looked for).
        """
        if uri.startswith("package://"):
            rest = uri[len("package://") :]
            package, _, sub = rest.partition("/")
            candidates = []
            pkg = self._lookup(package)
            if pkg is not None:
                candidates.append(pkg / sub)
            candidates += [Path(root) / package / sub for root in self._compat]
            for c in candidates:
                if c.is_file():
                    return c.resolve(), ""
            if pkg is None:
                where = f"no package {package!r} (no package.xml names it) and no {package}/{sub} in a search directory"
            else:
                where = f"package {package!r} is {pkg}, which has no file {sub!r}"
            return None, where
        if uri.startswith("file://"):
            path = Path(unquote(urlparse(uri).path))
        else:
            path = Path(uri)
            if not path.is_absolute() and base is not None:
                path = base / path
        if path.is_file():
            return path.resolve(), ""
        return None, f"no file {path}"
