"""Exceptions of mm-dyn.

Every error the library raises on purpose derives from :class:`MmDynError`, so a
caller can catch them all with one clause. Each subclass keeps the offending
values as attributes, and its message names the problem and the valid options.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence


class MmDynError(Exception):
    """Root of every exception raised by mm-dyn."""


def _options(options: Iterable[str], limit: int = 12) -> str:
    names = list(options)
    shown = ", ".join(repr(n) for n in names[:limit])
    if len(names) > limit:
        shown += f", ... ({len(names)} in all)"
    return shown


class URDFError(MmDynError):
    """A robot description is missing, unreadable or malformed.

    Attributes:
        source: The path or name that was given.
    """

    def __init__(self, source: object, reason: str) -> None:
        self.source = source
        self.reason = reason
        super().__init__(f"cannot load robot description {source!r}: {reason}")


class UnknownRobotError(URDFError):
    """A bundled robot name that does not exist.

    Attributes:
        name: The name that was given.
        options: The bundled names.
    """

    def __init__(self, name: str, options: Sequence[str]) -> None:
        self.name = name
        self.options = tuple(options)
        MmDynError.__init__(
            self,
            f"unknown robot {name!r}: neither a bundled robot nor an existing URDF file; "
            f"bundled robots are {_options(options)}",
        )
        self.source = name
        self.reason = "unknown robot"


class PackageNotFoundError(URDFError):
    """A ROS package (``$(find pkg)``, ``package://pkg/...``) or a file in one that cannot be found.

    Attributes:
        package: The package name, or the mesh filename (as written) that is not found.
        searched: The directories that were searched, in order.
        source: The description file that asked for it.
    """

    def __init__(self, source: object, package: str, searched: Sequence[str], what: str = "") -> None:
        self.package = package
        self.searched = tuple(searched)
        shown = ", ".join(self.searched) or "none (no package_dirs, ROS_PACKAGE_PATH or AMENT_PREFIX_PATH)"
        what = what or f"ROS package {package!r} not found"
        super().__init__(
            source,
            f"{what}; directories searched: {shown}; pass package_dirs=[...] (mm-dyn --package-dir DIR) "
            "with a directory that holds the package (a directory with a package.xml), or set ROS_PACKAGE_PATH",
        )


class XacroError(URDFError):
    """A xacro file that cannot be expanded (an undefined property, macro or argument, bad XML).

    Attributes:
        file: The xacro file being processed when the error occurred.
    """

    def __init__(self, source: object, file: str, reason: str) -> None:
        self.file = file
        super().__init__(source, f"xacro failed in {file}: {reason}")


class JointNotFoundError(MmDynError, KeyError):
    """A joint name that the model does not have.

    Attributes:
        name: The name that was given.
        options: Joint names of the model.
    """

    def __init__(self, name: str, options: Sequence[str], role: str = "joint") -> None:
        self.name = name
        self.options = tuple(options)
        self.role = role
        self.message = f"unknown {role} {name!r}; the model's joints are {_options(options, 60)}"
        Exception.__init__(self, self.message)

    def __str__(self) -> str:
        return self.message


class FrameNotFoundError(MmDynError, KeyError):
    """A frame name that the model does not have.

    Attributes:
        name: The name that was given.
        options: Frame names of the model (body and operational frames).
    """

    def __init__(self, name: str, options: Sequence[str]) -> None:
        self.name = name
        self.options = tuple(options)
        self.message = f"unknown frame {name!r}; valid frames include {_options(options, 40)}"
        Exception.__init__(self, self.message)

    def __str__(self) -> str:
        return self.message


class WheelError(MmDynError):
    """A wheel specification that cannot be used.

    Attributes:
        joint: The wheel joint's name.
    """

    def __init__(self, joint: str, reason: str) -> None:
        self.joint = joint
        self.reason = reason
        super().__init__(f"wheel {joint!r}: {reason}")


class PlatformError(MmDynError):
    """A platform whose constraints do not give a usable reduced velocity."""


class InconsistentSteeringError(PlatformError):
    """A coordinated steering angle disagrees with the instantaneous centre of rotation (ICR) of the others.

    With several steered wheels the base rolls only where every axle line meets the
    others' ICR; :meth:`~mm_dyn.MobileManipulator.consistent_steering` sets the
    coordinated angles.

    Attributes:
        joint: The coordinated steering joint.
        defining: The two axle lines (steering joints or a fixed wheel) that set the ICR.
        angle: Its steering angle [rad].
        consistent: The consistent angle nearest to it [rad].
    """

    def __init__(self, joint: str, defining: tuple[str, str], angle: float, consistent: float, mismatch: float) -> None:
        self.joint = joint
        self.defining = tuple(defining)
        self.angle = float(angle)
        self.consistent = float(consistent)
        super().__init__(
            f"steering joint {joint!r} at {angle:.6g} rad disagrees with the instantaneous centre of rotation of "
            f"{defining[0]!r} and {defining[1]!r} (it should be {consistent:.6g} rad; sine of the mismatch "
            f"{mismatch:.3g}): the wheels would slip. Set the coordinated steering angles with "
            "q = robot.consistent_steering(q)"
        )


class ShapeError(MmDynError, ValueError):
    """An array argument has the wrong shape.

    Attributes:
        name: The argument's name.
        expected: The expected shape.
        actual: The shape that was given.
    """

    def __init__(self, name: str, expected: tuple, actual: tuple, hint: str = "") -> None:
        self.name = name
        self.expected = tuple(expected)
        self.actual = tuple(actual)
        msg = f"{name} has shape {self.actual}, expected {self.expected}"
        if hint:
            msg += f" ({hint})"
        super().__init__(msg)


class NonFiniteError(MmDynError, ValueError):
    """An array argument holds NaN or infinite entries.

    Attributes:
        name: The argument's name.
        indices: Indices of the offending entries.
        labels: Names of the offending entries, where known.
    """

    def __init__(self, name: str, indices: Sequence[int], labels: Sequence[str] = ()) -> None:
        self.name = name
        self.indices = tuple(int(i) for i in indices)
        self.labels = tuple(labels)
        where = ", ".join(self.labels) if self.labels else str(list(self.indices))
        super().__init__(f"{name} holds NaN or inf at {where}")


class ModelVariantError(MmDynError, ValueError):
    """An unknown dynamic-model variant.

    Attributes:
        variant: The name that was given.
        options: The valid names.
    """

    def __init__(self, variant: object, options: Sequence[str]) -> None:
        self.variant = variant
        self.options = tuple(options)
        super().__init__(f"unknown model variant {variant!r}; valid variants are {_options(options)}")


class SingularConfigurationError(MmDynError):
    """A matrix that the computation must invert is singular at this state.

    Attributes:
        what: The matrix.
        condition: Its condition number (inf when exactly singular).
    """

    def __init__(self, what: str, condition: float, hint: str = "") -> None:
        self.what = what
        self.condition = float(condition)
        msg = f"{what} is singular at this configuration (condition number {self.condition:.3g})"
        if hint:
            msg += f": {hint}"
        super().__init__(msg)


class SimulationError(MmDynError):
    """A simulation that cannot go on (diverged state, bad controller output).

    Attributes:
        time: The time [s] at which it stopped.
    """

    def __init__(self, time: float, reason: str) -> None:
        self.time = float(time)
        self.reason = reason
        super().__init__(f"simulation stopped at t = {time:.6g} s: {reason}")


class CostLimitError(SimulationError):
    """A plan evaluation stopped once its running cost passed the limit it was given.

    Attributes:
        time: The time [s] at which it stopped.
        limit: The limit the running cost passed (of the whole plan, from a planner's call).
        cost: The running cost when it stopped (> ``limit``).
    """

    def __init__(self, time: float, limit: float, cost: float) -> None:
        self.limit = float(limit)
        self.cost = float(cost)
        super().__init__(time, f"the running cost {cost:.6g} exceeded the limit {limit:.6g}")


class ExperimentError(MmDynError):
    """One or more experiments of ``mm-dyn reproduce all`` failed.

    Attributes:
        failed: Experiment name -> its log file.
    """

    def __init__(self, failed: dict[str, str]) -> None:
        self.failed = dict(failed)
        names = ", ".join(f"{name} (log: {log})" for name, log in self.failed.items())
        super().__init__(f"experiments failed: {names}; their output above ends with the error")


class InvalidArgumentError(MmDynError, ValueError):
    """An argument outside its valid range or set.

    Attributes:
        name: The argument's name.
        value: The value that was given.
    """

    def __init__(self, name: str, value: object, expected: str) -> None:
        self.name = name
        self.value = value
        self.expected = expected
        super().__init__(f"{name} = {value!r} is invalid: expected {expected}")
