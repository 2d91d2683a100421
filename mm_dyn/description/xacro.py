"""Expanding a ``.urdf.xacro`` file with the ``xacro`` package from PyPI, without ROS.

``xacro`` resolves ``$(find pkg)`` through ``ament_index_python`` (ROS 2's
package index, which is not on PyPI): ``xacro.substitution_args._eval_find``
imports it on every call, and the same function backs ``$(eval find('pkg'))``.
xacro has no hook to supply a resolver, so :func:`expand_xacro` replaces that
one function (and its ``$(eval)`` entry) by :meth:`PackageIndex.find` for the
duration of one expansion, under a lock, and puts the originals back even when
the expansion fails. xacro keeps its state in module globals (the file stack,
the argument table), which the lock also protects.

A xacro file is a program: ``${...}`` and ``$(eval ...)`` are Python
expressions that xacro evaluates (with few builtins), so expand only
descriptions you trust, as with ROS's own ``xacro``.

A ``$(find pkg)`` of a package that is not found is an error only where the
robot's model needs it (an include, a ``xacro.load_yaml``, a link or joint
attribute); in ``<gazebo>``, ``<ros2_control>`` or ``<transmission>`` elements
it is a warning, and in the default of an argument that is given nothing: see
:mod:`~mm_dyn.description._unresolved`. xacro's failures are translated into
messages that name the cause and what to pass (:mod:`~mm_dyn.description._hints`).

Arguments (``xacro_args``) are checked: every name given must be an argument
the description uses (an ``<xacro:arg>`` or a ``$(arg ...)``), so a misspelt
argument is an error rather than a silently ignored one.
"""

from __future__ import annotations

import re
import threading
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ..exceptions import InvalidArgumentError, MmDynError, PackageNotFoundError, XacroError
from . import _hints, _unresolved
from .packages import PackageIndex

_LOCK = threading.Lock()
INSTALL_HINT = "pip install xacro  (a dependency of mm-dyn)"


@dataclass(frozen=True)
class XacroResult:
    """A xacro file expanded to URDF.

    Attributes:
        xml: The URDF XML text.
        files: Every file that was included, in order.
        args: Every argument the description used, with its value (given or default).
        unresolved: {package: where its path went} for every ``$(find pkg)`` of a package not
            found that the model does not need (``"unused"``, ``"gazebo"`` and the other ignored
            elements, ``"mesh"``); see :mod:`~mm_dyn.description._unresolved`.
    """

    xml: str
    files: tuple[Path, ...]
    args: dict[str, str]
    unresolved: dict[str, str] = field(default_factory=dict)


class UnresolvedPackageWarning(UserWarning):
    """A ``$(find pkg)`` of a package not found, used only where mm-dyn reads nothing (``<gazebo>``, ...)."""


class _TrackedArgs(dict):
    """xacro's argument table; records the names xacro looks up (``$(arg)``, ``<xacro:arg>``)."""

    def __init__(self, given: Mapping[str, str]) -> None:
        super().__init__(given)
        self.used: list[str] = []

    def _note(self, key) -> None:
        if key not in self.used:
            self.used.append(key)

    def __getitem__(self, key):
        self._note(key)
        return super().__getitem__(key)

    def __contains__(self, key) -> bool:
        self._note(key)
        return super().__contains__(key)

    def get(self, key, default=None):
        self._note(key)
        return super().get(key, default)


def _arg_text(name: str, value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str | int | float | Path):
        return str(value)
    raise InvalidArgumentError(f"xacro_args[{name!r}]", value, "a string, number or bool")


def _check_args(xacro_args) -> dict[str, str]:
    if xacro_args is None:
        return {}
    if not isinstance(xacro_args, Mapping):
        raise InvalidArgumentError("xacro_args", xacro_args, "a dict {argument name: value}, e.g. {'prefix': 'a_'}")
    out = {}
    for k, v in xacro_args.items():
        if not isinstance(k, str) or not k:
            raise InvalidArgumentError("xacro_args", xacro_args, "argument names as non-empty strings")
        out[k] = _arg_text(k, v)
    return out


def _mentions(text: str, name: str) -> bool:
    """Whether ``text`` declares or uses the argument ``name`` (a branch xacro skipped, say)."""
    n = re.escape(name)
    return (
        re.search(rf"""\$\(arg\s+{n}\s*\)|<xacro:arg[^>]*name\s*=\s*["']{n}["']|arg\(\s*["']{n}["']""", text)
        is not None
    )


def _chain(exc: BaseException | None):
    """``exc`` and the errors inside xacro's wrapping (``XacroException.exc``, ``__cause__``, ``__context__``)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        yield exc
        exc = getattr(exc, "exc", None) or exc.__cause__ or exc.__context__


def _mm_dyn_cause(exc: BaseException) -> MmDynError | None:
    """Our own error inside xacro's wrapping."""
    return next((e for e in _chain(exc) if isinstance(e, MmDynError)), None)


def _os_error(exc: BaseException) -> OSError | None:
    """A file xacro could not open (an include, a ``xacro.load_yaml``) inside its wrapping."""
    return next((e for e in _chain(exc) if isinstance(e, OSError) and getattr(e, "filename", None)), None)


def _texts(path: Path, text: str | None, included, current: str) -> list[str]:
    """The texts of the description's files read so far (the current one first), for hints."""
    files = dict.fromkeys([Path(current), path, *(Path(f) for f in included if f)])
    out = [text] if text is not None else []
    for f in files:
        try:
            out.append(f.read_text(errors="replace"))
        except OSError:
            pass
    return out


def _where(xacro_module) -> tuple[str, str]:
    files = [f for f in (xacro_module.filestack or []) if f]
    macros = [m.body.getAttribute("name") for m in (xacro_module.macrostack or []) if getattr(m, "body", None)]
    file = files[-1] if files else "?"
    context = []
    if macros:
        context.append("in macro " + " called from ".join(repr(m) for m in reversed(macros)))
    if len(files) > 1:
        context.append("included from " + " from ".join(reversed(files[:-1])))
    return str(file), "; ".join(context)


def _placeholder_in(exc: BaseException) -> str | None:
    """The package whose placeholder path an error names (a file xacro could not open)."""
    return _unresolved.package_in(str(getattr(exc, "filename", None) or "") + " " + str(exc))


def _translate(exc: BaseException, path: Path, text, given, table, xacro_module, substitution_args) -> MmDynError:
    """The mm-dyn error for an exception of xacro: the file, the macro, the cause and what to pass."""
    import xml.parsers.expat  # noqa: PLC0415

    ours = _mm_dyn_cause(exc)
    if ours is not None:
        return ours
    file, context = _where(xacro_module)
    if isinstance(exc, xml.parsers.expat.ExpatError):
        return XacroError(str(path), file, f"not well-formed XML ({exc}){'; ' + context if context else ''}")
    reason = " ".join(str(exc).split()) or type(exc).__name__
    missing = _os_error(exc)
    if isinstance(getattr(exc, "exc", None), substitution_args.ArgException):
        name = str(exc.exc)
        default = _hints.arg_declaration(_texts(path, text, xacro_module.all_includes, file), name)
        reason = (
            f"argument {name!r} is used ($(arg {name})) but neither declared with a default "
            f"(<xacro:arg name=... default=...>) nor given; pass xacro_args={{{name!r}: ...}} "
            f"(mm-dyn --xacro-arg {name}:=VALUE); given: {given or 'none'}"
            if default is None
            else _hints.arg_used_before_declaration(name, default, file)
        )
    elif missing is not None:
        hint = _hints.missing_file(str(missing.filename), dict(dict.items(table)), given)
        reason += f" ({hint})" if hint else ""
    reason += _hints.unset_environment(reason)
    if "unknown macro name" in reason:
        reason += ' (is the file that defines it included? <xacro:include filename="$(find pkg)/urdf/x.xacro"/>)'
    return XacroError(str(path), file, reason + (f" ({context})" if context else ""))


def expand_xacro(
    path: Path,
    xacro_args: Mapping[str, object] | None = None,
    packages: PackageIndex | None = None,
    text: str | None = None,
) -> XacroResult:
    """Expand a xacro file to URDF, with ``$(find pkg)`` resolved by ``packages``.

    Args:
        path: The ``.xacro`` file.
        xacro_args: Values of its ``<xacro:arg>`` arguments, {name: value}
            (as ``name:=value`` on the ``xacro`` command line).
        packages: Where ``$(find pkg)`` looks (default: the file's own package,
            ``ROS_PACKAGE_PATH``, ``AMENT_PREFIX_PATH``).
        text: The file's text, if it was read already (it is not read again).

    Returns:
        The :class:`XacroResult`.

    A ``$(find pkg)`` of a package that is not found stands for a placeholder path; it is an
    error only where the model needs it (see :mod:`~mm_dyn.description._unresolved`): used
    only in ``<gazebo>``, ``<ros2_control>`` or ``<transmission>`` elements it gives an
    :class:`UnresolvedPackageWarning`, in a mesh filename a mesh not found, not used at all
    (the default of an argument given) nothing.

    Raises:
        PackageNotFoundError: a ``$(find pkg)`` names a package that is not found and that the
            model needs: an include, a ``xacro.load_yaml``, a link or joint attribute (the
            directories searched are listed, and the ``package.xml`` that declares it).
        XacroError: xacro failed (an undefined property, macro or argument, malformed XML, a
            missing include); the message names the file and the macro.
        InvalidArgumentError: an argument the description does not use.
    """
    try:
        import xacro as _xacro  # noqa: PLC0415
        from xacro import substitution_args  # noqa: PLC0415
    except ImportError as exc:
        raise XacroError(str(path), str(path), f"the xacro package cannot be imported ({exc}); {INSTALL_HINT}") from exc
    path = Path(path).resolve()
    given = _check_args(xacro_args)
    packages = packages if packages is not None else PackageIndex(source=path)
    table = _TrackedArgs(given)

    unresolved: dict[str, PackageNotFoundError] = {}  # packages not found, each with its error
    reasons: dict[str, str] = {}

    def find(package: str) -> str:
        try:
            return str(packages.find(package))
        except PackageNotFoundError as exc:
            if package not in unresolved:
                file, _ = _where(_xacro)
                hint = _hints.find_in_arg_default(package, file) + _hints.declared_dependency(package, file)
                reasons[package] = (
                    f"$(find {package}) in {file}: ROS package {package!r} not found "
                    f"(packages found: {', '.join(sorted(packages.packages())) or 'none'}){hint}"
                )
                unresolved[package] = PackageNotFoundError(str(path), package, exc.searched, reasons[package])
            return _unresolved.placeholder(package)  # an error where the model needs it (see _unresolved)

    with _LOCK:
        saved_find, saved_eval = substitution_args._eval_find, substitution_args._eval_dict.get("find")
        substitution_args._eval_find = find
        substitution_args._eval_dict["find"] = find
        try:
            # xacro.process_file without its banner, on the text read once
            _xacro.init_stacks(str(path))
            del _xacro.all_includes[:]
            doc = _xacro.parse(text if text is not None else None, str(path))
            _xacro.process_doc(doc, mappings=table)
            used = _unresolved.uses(doc)
            if used.needed:
                raise unresolved[used.needed[0]]
            xml_text = doc.toprettyxml(indent="  ")
            files = tuple(Path(f) for f in dict.fromkeys(_xacro.all_includes))
        except MmDynError:
            raise
        except Exception as exc:  # xacro raises XacroException and, from evaluated expressions, anything
            pending = next((p for p in map(_placeholder_in, _chain(exc)) if p in unresolved), None)
            if pending is not None:  # an include or a file (xacro.load_yaml) of a package not found
                raise unresolved[pending] from None
            raise _translate(exc, path, text, given, table, _xacro, substitution_args) from exc
        finally:
            substitution_args._eval_find = saved_find
            if saved_eval is None:
                substitution_args._eval_dict.pop("find", None)
            else:
                substitution_args._eval_dict["find"] = saved_eval
    for package, elements in used.ignored.items():
        warnings.warn(
            f"{path.name}: {reasons[package]}; its path is used only in <{'>, <'.join(elements)}> "
            "elements (simulator and hardware-interface settings, which mm-dyn does not read), which keep a "
            f"placeholder path ({_unresolved.placeholder(package)})",
            UnresolvedPackageWarning,
            stacklevel=3,
        )
    unused = [k for k in given if k not in table.used]
    if unused:  # an argument of a branch xacro skipped is still one of the description's
        texts = [text if text is not None else path.read_text(errors="replace")]
        texts += [f.read_text(errors="replace") for f in files if f.is_file()]
        unused = [k for k in unused if not any(_mentions(t, k) for t in texts)]
    if unused:
        declared = [k for k in table.used if k not in unused]
        raise InvalidArgumentError(
            "xacro_args",
            {k: given[k] for k in unused},
            f"arguments of {path.name}: {', '.join(declared) if declared else 'it declares none'}",
        )
    where = {pkg: "unused" for pkg in unresolved}
    where.update({pkg: "mesh" for pkg in used.meshes})
    where.update({pkg: ", ".join(elements) for pkg, elements in used.ignored.items()})
    args = {k: str(dict.__getitem__(table, k)) for k in table.used if k in table.keys()}
    return XacroResult(xml_text, files, args, where)
