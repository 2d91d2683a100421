"""``$(find pkg)`` of a package that is not found, resolved only where the robot's model needs it.

Upstream descriptions name packages the robot's kinematics and dynamics never
read: PMB2's ``gazebo.urdf.xacro`` writes
``$(find pmb2_controller_configuration)/config/...yaml`` into a ``<gazebo>``
plugin, Husky's ROS 2 ``husky.urdf.xacro`` has ``$(find husky_control)`` in the
default of an argument used only for simulation. ROS's xacro stops at the first
one; a user with the description package alone then has to fetch controller
configurations to compute a mass matrix.

So :func:`~mm_dyn.description.xacro.expand_xacro` lets a ``$(find pkg)`` that is
not found stand for :func:`placeholder` (a path under :data:`PLACEHOLDER`, which
does not exist) and, once xacro is done, looks where that path went
(:func:`uses`):

- nowhere (a default of an argument that was given, or a branch not taken): nothing is missing;
- only inside ``<gazebo>``, ``<ros2_control>`` or ``<transmission>`` elements (simulator and
  hardware-interface settings, which no consumer of the description reads): a warning names the package;
- into a ``<mesh>`` or ``<texture>`` filename: a mesh not found, as a ``package://`` one;
- anywhere else, or into a file xacro had to open (an include, a ``xacro.load_yaml``): the
  :class:`~mm_dyn.exceptions.PackageNotFoundError` of that ``$(find pkg)``, as before.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

#: The directory of the placeholder paths (it does not exist).
PLACEHOLDER = "/mm-dyn-package-not-found"
#: Elements whose content no consumer of the description reads.
IGNORED_ELEMENTS = ("gazebo", "ros2_control", "transmission")
_PATTERN = re.compile(re.escape(PLACEHOLDER) + r"/([^/\s\"'<>]+)")


def placeholder(package: str) -> str:
    """The path that stands for ``$(find package)``."""
    return f"{PLACEHOLDER}/{package}"


def package_in(text: str) -> str | None:
    """The package whose placeholder ``text`` holds, if any."""
    m = _PATTERN.search(text or "")
    return m.group(1) if m else None


@dataclass(frozen=True)
class Uses:
    """Where placeholders went in xacro's output.

    Attributes:
        needed: Packages used where the description's model needs them, in order.
        ignored: {package: the elements it is used in} for packages used only in
            :data:`IGNORED_ELEMENTS`.
        meshes: Packages used in mesh or texture filenames only.
    """

    needed: tuple[str, ...]
    ignored: dict[str, tuple[str, ...]]
    meshes: tuple[str, ...]


def uses(document) -> Uses:
    """Where placeholders are in a ``xml.dom.minidom`` document (xacro's output)."""
    needed: dict[str, None] = {}
    ignored: dict[str, dict[str, None]] = {}
    meshes: dict[str, None] = {}

    def note(value: str, stack: tuple[str, ...], is_filename: bool) -> None:
        for pkg in _PATTERN.findall(value):
            outer = next((t for t in stack if t in IGNORED_ELEMENTS), None)
            if outer is not None:
                ignored.setdefault(pkg, {})[outer] = None
            elif is_filename:
                meshes[pkg] = None
            else:
                needed[pkg] = None

    def walk(node, stack: tuple[str, ...]) -> None:
        for child in node.childNodes:
            if child.nodeType == child.ELEMENT_NODE:
                here = (*stack, child.tagName)
                for name, value in child.attributes.items():
                    note(value, here, name == "filename" and child.tagName in ("mesh", "texture"))
                walk(child, here)
            elif child.nodeType in (child.TEXT_NODE, child.CDATA_SECTION_NODE):
                note(child.data, stack, False)

    walk(document, ())
    for pkg in needed:
        ignored.pop(pkg, None)
        meshes.pop(pkg, None)
    return Uses(tuple(needed), {k: tuple(v) for k, v in ignored.items()}, tuple(meshes))
