"""What to tell a user when xacro fails on a real description package: the cause and what to pass.

xacro's own messages name the symptom (``No such file or directory``, ``Undefined
substitution argument``); upstream description packages fail in a few recurring
ways that the symptom alone does not explain:

- an argument used before its ``<xacro:arg>`` declaration (UR's ROS 2
  ``ur.urdf.xacro`` names the robot ``$(arg name)`` on the ``<robot>`` element
  and declares ``name`` inside it): xacro reads in document order, so the
  default does not apply there;
- a file (an include, a ``xacro.load_yaml``) whose path is built from argument
  values (``config/$(arg ur_type)/joint_limits.yaml``, an empty default);
- a file missing from a package that was found: another version (branch) of
  that package than the description expects (ROS 1 and ROS 2 branches rename files);
- a ``$(find pkg)`` in the default of an argument the user does not need
  (Husky's ``gazebo_controllers``): a given argument's default is not evaluated;
- a dependency the description's ``package.xml`` declares but the user has not fetched.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path

from .packages import enclosing_package, package_name

#: Entries of a directory listed in a hint.
LISTED = 12
_DEPEND_TAGS = ("depend", "exec_depend", "run_depend", "build_depend", "build_export_depend", "test_depend")


def _read(path: Path) -> str:
    try:
        return path.read_text(errors="replace")
    except OSError:
        return ""


def arg_declaration(texts: Sequence[str], name: str) -> str | None:
    """The ``default`` of ``<xacro:arg name="name" default="...">`` in one of ``texts``, or None."""
    n = re.escape(name)
    pattern = re.compile(rf"""<xacro:arg\b(?=[^>]*\bname\s*=\s*["']{n}["'])[^>]*\bdefault\s*=\s*(["'])(.*?)\1""", re.S)
    for text in texts:
        m = pattern.search(text)
        if m is not None:
            return m.group(2)
    return None


def arg_used_before_declaration(name: str, default: str, file: str) -> str:
    """The reason for an argument whose ``<xacro:arg>`` comes after its first use."""
    return (
        f"argument {name!r} is used ($(arg {name})) before its declaration <xacro:arg name={name!r} "
        f"default={default!r}> in {file}: xacro reads the file in document order (the <robot> element's own "
        f"attributes before its children), so the default does not apply there, and ROS's xacro fails the same "
        f"way; pass it: xacro_args={{{name!r}: {default!r}}} (mm-dyn --xacro-arg {name}:={default or 'VALUE'})"
    )


def _listing(directory: Path) -> str:
    try:
        children = [p for p in directory.iterdir() if not p.name.startswith(".")]
        entries = sorted(p.name + ("/" if p.is_dir() else "") for p in children)
    except OSError:
        return ""
    more = f", ... ({len(entries)} in all)" if len(entries) > LISTED else ""
    return f"{directory} holds: {', '.join(entries[:LISTED]) or 'nothing'}{more}"


def missing_file(filename: str, args: Mapping[str, str], given: Mapping[str, str]) -> str:
    """A sentence on why ``filename`` (an include or a ``xacro.load_yaml``) may be missing.

    Args:
        filename: The file xacro could not open.
        args: Every argument xacro had when it failed, {name: value}.
        given: The arguments the user gave.
    """
    notes = []
    if "package://" in filename:
        pkg = filename.split("package://", 1)[1].split("/", 1)[0]
        notes.append(f"xacro opens file names, not package:// URIs: write $(find {pkg})/... instead")
    path = Path(filename)
    absent = [p.name for p in [path, *path.parents] if p.name and not p.exists()]  # the path's missing part
    used = [
        f"{k}={v!r} ({'given' if k in given else 'its default'})"
        for k, v in args.items()
        if "package://" not in filename
        and v.strip()
        and any(re.search(rf"(?<![A-Za-z0-9]){re.escape(v)}(?![A-Za-z0-9])", part) for part in absent)
    ]
    if used:
        notes.append("the missing part of the path holds argument " + ", ".join(used) + ": pass another in xacro_args")
    if path.is_dir() or filename.endswith("/"):
        empty = [k for k, v in args.items() if not v.strip()]
        what = f" (arguments with empty values: {', '.join(empty)})" if empty else ""
        example = empty[0] if empty else "name"
        notes.append(
            f"it is a directory, not a file: an empty file name{what}; pass the file as the package's launch "
            f"file does, e.g. xacro_args={{{example!r}: '$(find pkg)/config/file.yaml'}}"
        )
    else:
        parent = next((p for p in path.parents if p.is_dir()), None)
        if parent is not None:
            pkg = enclosing_package(parent / "x")
            listing = _listing(parent)
            if listing:
                notes.append(listing)
            if pkg is not None and not used:
                notes.append(
                    f"it is in package {package_name(pkg)!r} ({pkg}): if that package is another version "
                    "(ROS 1 or ROS 2 branch) than the description expects, fetch the matching one"
                )
    return "; ".join(notes)


def find_in_arg_default(package: str, file: str) -> str:
    """A sentence when ``$(find package)`` is in the default of an ``<xacro:arg>`` of ``file``."""
    text = _read(Path(file))
    p = re.escape(package)
    m = re.search(
        rf"""<xacro:arg\b[^>]*\bname\s*=\s*["']([^"']+)["'][^>]*\bdefault\s*=\s*["'][^"']*\$\(find\s+{p}\s*\)""", text
    ) or re.search(
        rf"""<xacro:arg\b[^>]*\bdefault\s*=\s*["'][^"']*\$\(find\s+{p}\s*\)[^"']*["'][^>]*\bname\s*=\s*["']([^"']+)["']""",
        text,
    )
    if m is None:
        return ""
    name = m.group(1)
    return (
        f"; it is the default of argument {name!r}, which xacro evaluates unless the argument is given: "
        f"pass xacro_args={{{name!r}: ...}} (any value the description accepts, e.g. '' if it is used only "
        f"in a branch you do not enable) or the package"
    )


def declared_dependency(package: str, file: str) -> str:
    """A sentence when the ``package.xml`` of the package holding ``file`` declares ``package`` as a dependency."""
    own = enclosing_package(Path(file))
    if own is None:
        return ""
    try:
        root = ET.parse(own / "package.xml").getroot()
    except (ET.ParseError, OSError):
        return ""
    tags = sorted({e.tag for e in root if e.tag in _DEPEND_TAGS and (e.text or "").strip() == package})
    if not tags:
        return ""
    return (
        f"; {package_name(own)}'s package.xml declares it (<{tags[0]}>): fetch its sources (its repository, the "
        "branch for your ROS version) and pass the directory"
    )


def unset_environment(reason: str) -> str:
    """A sentence for ``$(env VAR)`` with ``VAR`` unset."""
    m = re.search(r"environment variable '?([A-Za-z_][A-Za-z0-9_]*)'? is not set", reason)
    if m is None:
        return ""
    return (
        f"; $(env {m.group(1)}) needs it: set it in the environment (export {m.group(1)}=...) before loading, "
        "or use $(optenv VAR default) in the description"
    )
