"""A study described by data: :class:`StudySpec` (from a dict or a TOML file) and :class:`RobotSpec`.

A study is the set of closed-loop runs (draw i, reference r, controller c) for
i < ``samples``: the plant is rebuilt from its description for every run and changed by
the conditions of draw i (:mod:`mm_dyn.studies.conditions`); every controller of the
study tracks reference r on the nominal ``model`` (what the controllers believe in).
Everything is plain data, so that a worker on another machine rebuilds the same robots.

TOML layout (see the README for a complete file)::

    name = "payload"
    t_final = 10.0            # [s]
    dt = 0.002                # [s], RK4 step
    samples = 200
    seed = 1
    references = ["line", "circle"]

    [plant]                   # the simulated truth
    robot = "omni_3dof"       # bundled name, or a URDF path with platform/wheels/end_effector
    [model]                   # the controllers' robot (default: the plant's description)
    robot = "omni_3dof"

    [controllers.sm]
    kind = "sliding_mode"     # or "computed_torque"
    lam = 3.0

    [[conditions]]
    kind = "payload"
    frame = "tool"
    distribution = "uniform"
    low = 0.0
    high = 1.0
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..exceptions import MmDynError
from .conditions import Condition, condition_from_dict
from .errors import StudySpecError

#: Controller kinds and their settings (with defaults) in a ``[controllers.NAME]`` table.
CONTROLLERS: dict[str, dict] = {
    "computed_torque": {"lam": None, "model": "full"},
    "sliding_mode": {
        "lam": None,
        "model": "full",
        "uncertainty_inertial": None,
        "uncertainty_damping": None,
        "eta_acceleration": None,
        "boundary_layer_bandwidth": None,
    },
}
#: References by name: the Section 5.2 set-up (platform centre on a line or a circle while
#: the platform turns at 1 deg/s and the arm joints follow ramps; a 1 s smooth start).
REFERENCES: tuple[str, ...] = ("circle", "line")
PLATFORMS: tuple[str, ...] = ("differential", "omnidirectional")
_TOP_KEYS = (
    "conditions",
    "controllers",
    "divergence_ee_error_m",
    "dt",
    "model",
    "name",
    "plant",
    "references",
    "samples",
    "seed",
    "t_final",
)
_ROBOT_KEYS = ("end_effector", "friction", "platform", "robot", "wheel_radius", "wheels")


@dataclass(frozen=True)
class RobotSpec:
    """How to build a robot anywhere: a bundled name, or a URDF path and its options.

    Attributes:
        robot: Bundled name (``mm_dyn.bundled_robots()``) or URDF path.
        platform: ``"differential"`` or ``"omnidirectional"`` (URDF paths only).
        wheels: Wheel joints (left, right for a differential drive).
        wheel_radius: [m], where the URDF has no wheel cylinder.
        end_effector: End-effector frame (default: the bundled one).
        friction: Keep the URDF's joint damping.
    """

    robot: str
    platform: str | None = None
    wheels: tuple[str, ...] = ()
    wheel_radius: float | None = None
    end_effector: str | None = None
    friction: bool = True

    @classmethod
    def from_dict(cls, d, where: str) -> RobotSpec:
        if isinstance(d, str):
            d = {"robot": d}
        if not isinstance(d, dict) or "robot" not in d:
            raise StudySpecError(where, d, "a table with a 'robot' key (bundled name or URDF path)")
        for k in d:
            if k not in _ROBOT_KEYS:
                raise StudySpecError(f"{where}.{k}", d[k], _ROBOT_KEYS)
        platform = d.get("platform")
        if platform is not None and platform not in PLATFORMS:
            raise StudySpecError(f"{where}.platform", platform, PLATFORMS)
        wheels = d.get("wheels", [])
        if not isinstance(wheels, list | tuple) or not all(isinstance(w, str) for w in wheels):
            raise StudySpecError(f"{where}.wheels", wheels, "a list of wheel joint names")
        if not isinstance(d["robot"], str) or not d["robot"]:
            raise StudySpecError(f"{where}.robot", d["robot"], "a bundled robot name or a URDF path (a string)")
        radius = d.get("wheel_radius")
        if radius is not None and (
            isinstance(radius, bool) or not isinstance(radius, int | float) or not 0 < radius < float("inf")
        ):
            raise StudySpecError(f"{where}.wheel_radius", radius, "a finite number > 0 [m]")
        end_effector = d.get("end_effector")
        if end_effector is not None and (not isinstance(end_effector, str) or not end_effector):
            raise StudySpecError(f"{where}.end_effector", end_effector, "a frame name (a string)")
        friction = d.get("friction", True)
        if not isinstance(friction, bool):
            raise StudySpecError(f"{where}.friction", friction, "true or false")
        return cls(d["robot"], platform, tuple(wheels), radius, end_effector, friction)

    def to_dict(self) -> dict:
        d = {"robot": self.robot, "friction": self.friction}
        for k in ("platform", "wheel_radius", "end_effector"):
            if getattr(self, k) is not None:
                d[k] = getattr(self, k)
        if self.wheels:
            d["wheels"] = list(self.wheels)
        return d

    def build(self):
        """A new :class:`~mm_dyn.MobileManipulator` with its own Pinocchio model."""
        from ..platforms import DifferentialDrive, Omnidirectional
        from ..robot import load

        platform = None
        if self.platform == "differential":
            platform = DifferentialDrive(*self.wheels, radius=self.wheel_radius)
        elif self.platform == "omnidirectional":
            platform = Omnidirectional(list(self.wheels), radius=self.wheel_radius)
        return load(self.robot, platform=platform, end_effector=self.end_effector, friction=self.friction)


@dataclass(frozen=True)
class ControllerSpec:
    """A controller of the study: its kind and settings (``None``: the Section 5.2 value).

    Attributes:
        name: Its name in the records (the TOML table name).
        kind: ``"computed_torque"`` or ``"sliding_mode"``.
        settings: λ [1/s] ``lam``, ``model``; for sliding mode the uncertainty ρ_I, ρ_D of
            bound (45), the reaching acceleration and the boundary-layer bandwidth β [rad/s].
    """

    name: str
    kind: str
    settings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"kind": self.kind, **{k: v for k, v in self.settings.items() if v is not None}}


@dataclass(frozen=True)
class StudySpec:
    """A study: plant, controllers, references, horizon and the sampled conditions.

    Attributes:
        name: Study name.
        plant: The simulated robot (nominal, before the conditions).
        model: The controllers' robot.
        controllers: The compared controllers.
        references: Reference names (:data:`REFERENCES`).
        t_final: Horizon [s] (> 0).
        dt: RK4 step [s] (> 0).
        samples: Number of draws of the conditions.
        seed: Root of the seed stream (:func:`mm_dyn.studies.samplers.run_rng`).
        conditions: The raw ``[[conditions]]`` tables (resolved by :meth:`resolve`).
        divergence_ee_error_m: A run whose end-effector error exceeds it [m] is marked diverged.
    """

    name: str
    plant: RobotSpec
    model: RobotSpec
    controllers: tuple[ControllerSpec, ...]
    references: tuple[str, ...]
    t_final: float
    dt: float
    samples: int
    seed: int
    conditions: tuple[dict, ...] = ()
    divergence_ee_error_m: float = 1.0

    # -- construction ----------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: dict) -> StudySpec:
        """Check the keys and values of a description (no robot is built: see :meth:`validate`)."""
        if not isinstance(d, dict):
            raise StudySpecError("study", d, "a table of keys " + ", ".join(_TOP_KEYS))
        for k in d:
            if k not in _TOP_KEYS:
                raise StudySpecError(k, d[k], _TOP_KEYS)
        if "plant" not in d:
            raise StudySpecError("plant", None, "a [plant] table with a 'robot' key")
        plant = RobotSpec.from_dict(d["plant"], "plant")
        model = RobotSpec.from_dict(d.get("model", plant.to_dict()), "model")
        ctrls = d.get("controllers")
        if not isinstance(ctrls, dict) or not ctrls:
            raise StudySpecError(
                "controllers", ctrls, "tables [controllers.NAME] with kind = " + " or ".join(CONTROLLERS)
            )
        controllers = []
        for name, c in ctrls.items():
            where = f"controllers.{name}"
            if not isinstance(c, dict):
                raise StudySpecError(where, c, "a table with a 'kind' key")
            kind = c.get("kind", name)
            if kind not in CONTROLLERS:
                raise StudySpecError(f"{where}.kind", kind, sorted(CONTROLLERS))
            settings = dict(CONTROLLERS[kind])
            for k, v in c.items():
                if k == "kind":
                    continue
                if k not in settings:
                    raise StudySpecError(f"{where}.{k}", v, sorted(CONTROLLERS[kind]))
                if k != "model" and (isinstance(v, bool) or not isinstance(v, int | float) or v < 0):
                    raise StudySpecError(f"{where}.{k}", v, "a number ≥ 0")
                settings[k] = v
            controllers.append(ControllerSpec(str(name), kind, settings))
        refs = d.get("references", list(REFERENCES))
        if isinstance(refs, str):
            refs = [refs]
        if not isinstance(refs, list | tuple) or not refs:
            raise StudySpecError("references", refs, "a non-empty list of " + ", ".join(REFERENCES))
        for r in refs:
            if r not in REFERENCES:
                raise StudySpecError("references", r, REFERENCES)
        t_final = _positive(d, "t_final", None)
        dt = _positive(d, "dt", 2e-3)
        samples = d.get("samples", 1)
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise StudySpecError("samples", samples, "an integer ≥ 1")
        seed = d.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise StudySpecError("seed", seed, "an integer ≥ 0")
        conditions = d.get("conditions", [])
        if not isinstance(conditions, list):
            raise StudySpecError("conditions", conditions, "an array of tables [[conditions]]")
        name = d.get("name", "study")
        if not isinstance(name, str) or not name:
            raise StudySpecError("name", name, "a non-empty string")
        return cls(
            name,
            plant,
            model,
            tuple(controllers),
            tuple(refs),
            t_final,
            dt,
            samples,
            seed,
            tuple(dict(c) if isinstance(c, dict) else c for c in conditions),
            _positive(d, "divergence_ee_error_m", 1.0),
        )

    @classmethod
    def from_toml(cls, path: str | Path) -> StudySpec:
        """Read and check a TOML study file."""
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError as exc:
            raise StudySpecError("file", str(path), "an existing TOML study file") from exc
        except OSError as exc:  # a directory, no permission
            raise StudySpecError("file", str(path), f"a readable TOML study file ({exc.strerror})") from exc
        except UnicodeDecodeError as exc:
            raise StudySpecError("file", str(path), f"a UTF-8 text file, as TOML is ({exc.reason})") from exc
        except tomllib.TOMLDecodeError as exc:
            raise StudySpecError("file", str(path), f"valid TOML ({exc})") from exc
        return cls.from_dict(data)

    def to_dict(self) -> dict:
        """The description as plain data (JSON/TOML-able); ``from_dict(to_dict())`` gives it back."""
        return {
            "name": self.name,
            "plant": self.plant.to_dict(),
            "model": self.model.to_dict(),
            "controllers": {c.name: c.to_dict() for c in self.controllers},
            "references": list(self.references),
            "t_final": self.t_final,
            "dt": self.dt,
            "samples": self.samples,
            "seed": self.seed,
            "conditions": [dict(c) for c in self.conditions],
            "divergence_ee_error_m": self.divergence_ee_error_m,
        }

    def to_json(self) -> str:
        """:meth:`to_dict` as canonical JSON (sorted keys): what a worker receives."""
        return json.dumps(self.to_dict(), sort_keys=True)

    def with_samples(self, samples: int) -> StudySpec:
        """The same study with another number of draws (same seed stream)."""
        d = self.to_dict()
        d["samples"] = samples
        return StudySpec.from_dict(d)

    # -- checks that need the robots -------------------------------------------------------
    def resolve(self, plant=None) -> tuple[Condition, ...]:
        """The conditions resolved on the nominal plant (every name checked)."""
        plant = self.plant.build() if plant is None else plant
        return tuple(condition_from_dict(c, plant, f"conditions[{i}]") for i, c in enumerate(self.conditions))

    def validate(self) -> None:
        """Build both robots, resolve the conditions and the controllers once at the nominal state.

        Raises:
            StudySpecError: naming the key, the value and the valid options, before any run.
        """
        from ..robot import bundled_robots

        robots = {}
        for key in ("plant", "model"):
            spec = getattr(self, key)
            try:
                robots[key] = spec.build()
            except MmDynError as exc:
                raise StudySpecError(
                    f"{key}.robot", spec.robot, f"a bundled robot {list(bundled_robots())} or a loadable URDF ({exc})"
                ) from exc
        self.resolve(robots["plant"])
        if robots["plant"].nv != robots["model"].nv:
            raise StudySpecError("model.robot", self.model.robot, f"a robot with the plant's nv = {robots['plant'].nv}")
        from .runner import build_controller, reference

        for r in self.references:
            ref = reference(r)
            if ref.dim != robots["model"].nv:
                raise StudySpecError("references", r, f"a reference of dimension nv = {robots['model'].nv}")
            for c in self.controllers:
                try:
                    build_controller(c, robots["model"], ref)
                except MmDynError as exc:
                    raise StudySpecError(
                        f"controllers.{c.name}", c.to_dict(), f"settings valid for this robot ({exc})"
                    ) from exc


def _positive(d: dict, key: str, default) -> float:
    if key not in d:
        if default is None:
            raise StudySpecError(key, None, "a number > 0 [s]")
        return float(default)
    val = d[key]
    if isinstance(val, bool) or not isinstance(val, int | float) or not val > 0 or val == float("inf"):
        raise StudySpecError(key, val, "a finite number > 0")
    return float(val)


__all__ = ["CONTROLLERS", "PLATFORMS", "REFERENCES", "ControllerSpec", "RobotSpec", "StudySpec"]
