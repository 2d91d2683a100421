"""Build-time sources of the documentation site: the API reference and the notebooks.

``docs/conf.py`` calls :func:`write_api` and :func:`stage_notebooks` when Sphinx
starts, so the site follows the code without anyone editing ``docs/``:

- The API reference has one page per public namespace: ``mm_dyn`` itself, every
  public subpackage (a package under ``mm_dyn`` whose name has no leading
  underscore and that defines ``__all__``, found on disk and in the
  ``[tool.setuptools]`` packages of ``pyproject.toml``, which maps
  ``mm_dyn.controllers`` to the source folder ``controllers/``), and every public
  leaf module (a top-level module with ``__all__`` that the library itself never
  imports, such as ``mm_dyn.testing``). A page
  lists the namespace's ``__all__`` in a summary table and then documents each
  name from its docstring (autodoc, Google style through napoleon). A new
  subpackage, or a new name in an ``__all__``, appears at the next build.
- The notebooks ``notebooks/NN_*.py`` (jupytext percent format) are converted to
  ``docs/notebooks/NN_*.ipynb``, which myst-nb executes during the build.

Both outputs are generated (``docs/api/generated/``, ``docs/notebooks/``) and
ignored by git.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
API_DIR = DOCS / "api" / "generated"
NOTEBOOK_DIR = DOCS / "notebooks"
NOTEBOOK_SOURCES = ROOT / "notebooks"
PACKAGE = "mm_dyn"


@dataclass(frozen=True)
class ApiEntry:
    """One documented name.

    Attributes:
        namespace: The public namespace it is documented under (``mm_dyn.planning``).
        name: Its name in that namespace's ``__all__``.
        kind: ``"class"``, ``"exception"``, ``"function"`` or ``"data"``.
        alias_of: For an object that an earlier namespace (``mm_dyn`` before its
            subpackages) also exports, the target it is documented at; else ``None``.
            Sphinx documents one object once; its other names get a short entry
            that links there.
    """

    namespace: str
    name: str
    kind: str
    alias_of: str | None = None

    @property
    def target(self) -> str:
        """The dotted path the reference documents it at (``mm_dyn.planning.Planner``)."""
        return f"{self.namespace}.{self.name}"


def public_subpackages() -> list[str]:
    """Dotted names of the public subpackages of ``mm_dyn`` (no leading underscore), sorted.

    They are collected from the package's folders (``pkgutil``) and from the
    ``[tool.setuptools] packages`` of ``pyproject.toml`` (a subpackage mapped from
    another source folder, as ``mm_dyn.controllers`` is, is not under
    ``mm_dyn/`` in an editable install). Only one level below ``mm_dyn``.
    """
    package = importlib.import_module(PACKAGE)
    names = {f"{PACKAGE}.{m.name}" for m in pkgutil.iter_modules(package.__path__) if m.ispkg}
    pyproject = ROOT / "pyproject.toml"
    if pyproject.is_file():
        declared = tomllib.loads(pyproject.read_text(encoding="utf-8"))
        for name in declared.get("tool", {}).get("setuptools", {}).get("packages", []):
            if name.count(".") == 1 and name.startswith(PACKAGE + "."):
                names.add(name)
    return sorted(n for n in names if not n.rsplit(".", 1)[1].startswith("_"))


def public_leaf_modules() -> list[str]:
    """Top-level modules of ``mm_dyn`` meant for users: they define ``__all__`` and the library never imports them.

    ``mm_dyn.testing`` (random robots) is one: a namespace of its own, not an
    implementation module whose names ``mm_dyn`` or a subpackage re-exports (those
    are imported by ``mm_dyn/__init__.py`` or by other modules, and documented
    where they are re-exported).
    """
    package = importlib.import_module(PACKAGE)
    folder = Path(package.__file__).parent
    sources = {p: p.read_text(encoding="utf-8") for p in folder.rglob("*.py")}
    found = []
    for info in pkgutil.iter_modules(package.__path__):
        if info.ispkg or info.name.startswith("_") or info.name in ("cli", "__main__"):
            continue
        imported = re.compile(
            rf"(from\s+(\.{{1,2}}|{PACKAGE}\.)({info.name})\b|import\s+{PACKAGE}\.{info.name}\b"
            rf"|from\s+(\.|{PACKAGE})\s+import\s+[^\n]*\b{info.name}\b)"
        )
        own = folder / f"{info.name}.py"
        if any(imported.search(text) for path, text in sources.items() if path != own):
            continue
        found.append(f"{PACKAGE}.{info.name}")
    return sorted(found)


def public_namespaces() -> list[str]:
    """``mm_dyn``, every public subpackage and every public leaf module that imports and defines ``__all__``."""
    found = [PACKAGE]
    for name in sorted(public_subpackages() + public_leaf_modules()):
        try:
            module = importlib.import_module(name)
        except ImportError:  # a data-only folder (mm_dyn.urdf in an editable install)
            continue
        if hasattr(module, "__all__"):
            found.append(name)
    return found


def _kind(obj) -> str:
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if inspect.isroutine(obj) or (callable(obj) and hasattr(obj, "__wrapped__")):
        return "function"
    return "data"


def api_entries() -> dict[str, list[ApiEntry]]:
    """Every public namespace's documented names, in ``__all__``'s order."""
    entries: dict[str, list[ApiEntry]] = {}
    documented: dict[int, str] = {}
    for namespace in public_namespaces():
        module = importlib.import_module(namespace)
        chosen = []
        for name in module.__all__:
            obj = getattr(module, name)
            kind = _kind(obj)
            first = documented.get(id(obj)) if kind != "data" else None
            chosen.append(ApiEntry(namespace, name, kind, first))
            if first is None and kind != "data":
                documented[id(obj)] = f"{namespace}.{name}"
        entries[namespace] = chosen
    return entries


def _summary(module) -> str:
    """The first line of a module's docstring, without its final full stop."""
    doc = inspect.getdoc(module) or ""
    return doc.strip().splitlines()[0].rstrip(".") if doc.strip() else ""


_DIRECTIVES = {
    "class": ".. autoclass:: {target}\n   :members:\n   :show-inheritance:\n   :special-members: __call__\n",
    "exception": ".. autoexception:: {target}\n   :show-inheritance:\n",
    "function": ".. autofunction:: {target}\n",
    # not autodata: a constant's docstring would be its type's (tuple's, dict's)
    "data": ".. py:data:: {name}\n   :type: {type}\n   :value: {value}\n\n   {doc}\n",
}


def _short_value(obj) -> str:
    text = repr(obj)
    if len(text) > 90 or "\n" in text:
        text = f"{type(obj).__name__} of {len(obj)} items" if hasattr(obj, "__len__") else type(obj).__name__
    return text.replace("`", "'")


def constant_doc(namespace: str, name: str, obj) -> str:
    """A constant's ``#:`` comment where it is defined (any loaded ``mm_dyn`` module), else a plain line."""
    import sys  # noqa: PLC0415

    for module_name, module in sorted(sys.modules.items()):
        if not module_name.startswith(PACKAGE) or getattr(module, name, None) is not obj:
            continue
        try:
            source = inspect.getsource(module)
        except (OSError, TypeError):
            continue
        match = re.search(rf"((?:^#:.*\n)+)^{re.escape(name)}\b", source, re.M)
        if match:
            return " ".join(line[2:].strip() for line in match.group(1).splitlines())
    return f"A constant of ``{namespace}``."


_LITERAL = re.compile(r"(``.+?``)")


def escape_bars(line: str) -> str:
    """``|x|`` read as an absolute value or a norm, not as a reST substitution (inline literals left alone)."""
    return "".join(p if p.startswith("``") else p.replace("|", "\\|") for p in _LITERAL.split(line))


_EQUATION_START = re.compile(r"^(\s*)\((\d+)\)(\s)")


def escape_equation_starts(lines: list[str]) -> None:
    """A paragraph that opens with an equation number, "(23) and (27) for one task", is not a list.

    reST reads "(23) text" at the start of a paragraph as an enumerated list starting at 23 and drops the
    number from the text. Such a line is escaped, in place, unless the next line goes on with "(24)"
    (a real list).
    """
    for i, line in enumerate(lines):
        match = _EQUATION_START.match(line)
        if not match or (i > 0 and lines[i - 1].strip()):
            continue
        following = next((nxt for nxt in lines[i + 1 :] if nxt.strip()), "")
        if following.strip().startswith(f"({int(match.group(2)) + 1})"):
            continue
        lines[i] = f"{match.group(1)}\\({match.group(2)}){line[match.end(2) + 1 :]}"


def _alias_source(entry: ApiEntry, obj) -> str:
    directive = {"class": "py:class", "exception": "py:exception", "function": "py:function"}[entry.kind]
    signature = ""
    if entry.kind == "function":
        try:
            signature = str(inspect.signature(obj))
        except (TypeError, ValueError):
            signature = "(*args, **kwargs)"
        if "\n" in signature or "<" in signature:
            signature = "(...)"
    doc = inspect.getdoc(obj) or ""
    summary = escape_bars(doc.strip().split("\n\n")[0].replace("\n", " ")) if doc.strip() else ""
    role = {"class": "class", "exception": "exc", "function": "func"}[entry.kind]
    return (
        f".. {directive}:: {entry.name}{signature}\n   :no-contents-entry:\n\n"
        f"   The same object as :{role}:`{entry.alias_of}`, documented there. {summary}\n"
    )


def _source_digest(module, entries: list[ApiEntry]) -> str:
    """SHA-1 of the source files that define the page's module and names."""
    import hashlib  # noqa: PLC0415

    files = set()
    for obj in [module, *(getattr(module, e.name) for e in entries)]:
        try:
            files.add(inspect.getsourcefile(obj if inspect.ismodule(obj) or _kind(obj) != "data" else module))
        except TypeError:
            continue
    digest = hashlib.sha1()
    for path in sorted(f for f in files if f):
        digest.update(Path(path).read_bytes())
    return digest.hexdigest()[:16]


def page_source(namespace: str, entries: list[ApiEntry]) -> str:
    """The reStructuredText page of one namespace."""
    module = importlib.import_module(namespace)
    summary = _summary(module)
    title = f"``{namespace}``"
    del summary  # the module docstring below opens with it
    lines = [
        f".. This page is generated by docs/apigen.py from {namespace}.__all__; edit the docstrings, not this file.",
        f".. Source digest {_source_digest(module, entries)}: a changed docstring changes this page, so that an",
        "   incremental build reads it again (Sphinx does not watch the modules autodoc imports).",
        "",
        title,
        "=" * len(title),
        "",
        f".. automodule:: {namespace}",
        "   :no-members:",
        "",
    ]
    if namespace != PACKAGE:
        lines += [f"Import: ``from {namespace} import ...``.", ""]
    lines += [".. currentmodule:: " + namespace, "", ".. autosummary::", "   :nosignatures:", ""]
    lines += [f"   {e.name}" for e in entries] + [""]
    for kind, heading in (
        ("class", "Classes"),
        ("function", "Functions"),
        ("exception", "Exceptions"),
        ("data", "Constants"),
    ):
        chosen = [e for e in entries if e.kind == kind]
        if not chosen:
            continue
        lines += [heading, "-" * len(heading), ""]
        for e in chosen:
            obj = getattr(module, e.name)
            if e.alias_of is not None:
                lines.append(_alias_source(e, obj))
                continue
            lines.append(
                _DIRECTIVES[kind].format(
                    target=e.target,
                    name=e.name,
                    value=_short_value(obj),
                    type=type(obj).__name__,
                    doc=constant_doc(namespace, e.name, obj) if kind == "data" else "",
                )
            )
    return "\n".join(lines)


def summary_source(entries: dict[str, list[ApiEntry]]) -> str:
    """The API index's table: each namespace, what it is, how many names it documents."""
    lines = [
        ".. list-table::",
        "   :header-rows: 1",
        "   :widths: 30 60 10",
        "",
        "   * - namespace",
        "     - what",
        "     - names",
    ]
    for namespace, chosen in entries.items():
        summary = escape_bars(_summary(importlib.import_module(namespace)))
        lines += [f"   * - :doc:`/api/generated/{namespace}`", f"     - {summary}", f"     - {len(chosen)}"]
    return "\n".join(lines) + "\n"


def write_api(out: Path = API_DIR) -> dict[str, list[ApiEntry]]:
    """Write one page per public namespace under ``out`` (stale pages removed); returns what was documented."""
    out.mkdir(parents=True, exist_ok=True)
    entries = api_entries()
    wanted = {f"{namespace}.rst": page_source(namespace, chosen) for namespace, chosen in entries.items()}
    wanted["_summary.rst"] = summary_source(entries)
    for old in out.glob("*.rst"):
        if old.name not in wanted:
            old.unlink()
    for name, text in wanted.items():
        _write_if_changed(out / name, text)
    return entries


def stage_notebooks(out: Path = NOTEBOOK_DIR, sources: Path = NOTEBOOK_SOURCES) -> list[Path]:
    """Convert every ``notebooks/NN_*.py`` (jupytext percent format) to ``out/NN_*.ipynb`` for myst-nb.

    A file is rewritten only when its content changes, so that an unchanged
    notebook keeps its cached execution. Stale notebooks are removed.
    """
    import jupytext  # noqa: PLC0415
    import nbformat  # noqa: PLC0415

    out.mkdir(parents=True, exist_ok=True)
    written = []
    for source in sorted(sources.glob("[0-9][0-9]_*.py")):
        nb = jupytext.read(source)
        nb.metadata.pop("jupytext", None)
        target = out / f"{source.stem}.ipynb"
        _write_if_changed(target, nbformat.writes(nb))
        written.append(target)
    for old in out.glob("*.ipynb"):
        if old not in written:
            old.unlink()
    return written


def notebook_title(path: Path) -> str:
    """The first Markdown heading of a jupytext source, without the leading ``#``."""
    match = re.search(r"^# #\s+(.+)$", path.read_text(encoding="utf-8"), re.M)
    return match.group(1).strip() if match else path.stem


def _write_if_changed(path: Path, text: str) -> None:
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")
