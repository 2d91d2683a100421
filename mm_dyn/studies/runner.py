"""One closed-loop run of a study, from plain data to one record of metrics.

:func:`run_one` is what every worker executes: it receives the study's JSON description
and the run's (draw, reference, controller), rebuilds the robots from their description
(a per-process cache of the nominal robots, copied for each run), draws the conditions of
the draw from :func:`~mm_dyn.studies.samplers.run_rng`, simulates and returns a flat dict.
A run that raises gives a record with ``status = "error"`` and the exception; a state
that becomes NaN/inf, or an end-effector error beyond ``divergence_ee_error_m``, gives
``status = "diverged"`` and the reason. Metrics (definitions of
:mod:`mm_dyn.experiments._report`):

- ``ee_rms_m``, ``ee_max_m``: RMS / max over time of |p_ee(q(t)) - p_ee(q_d(t))| [m];
- ``joint_rms.<c>``, ``joint_max.<c>``: of q_c - q_{d,c} per tracked coordinate [m or rad];
- ``tau_peak_Nm``, ``tau_rms_Nm``: max_t,i |τ_i|, sqrt(mean_t |τ|²) [N·m];
- ``slip_max_m_per_s``: max_t |A(q) q'| of the rolling constraints [m/s];
- ``min_tip_over_margin_m``, ``max_friction_utilisation``, ``min_normal_N``: the ground forces at
  every sample (:func:`~mm_dyn.experiments._report.ground_metrics`): smallest signed ZMP margin to
  the support polygon's edge [m] (negative: tips), largest |f_t| / (μ N) of any wheel [-] (above 1:
  slips), smallest wheel load [N]; NaN with the reason in ``ground_contact`` where the plant has no
  support polygon (``ground_contact`` is empty otherwise), NaN for a run that raised;
- ``wall_time_s``: seconds of the simulation.
"""

from __future__ import annotations

import functools
import threading
import time
import traceback

import numpy as np

from ..exceptions import SimulationError
from ..experiments._report import rms, vmax
from .samplers import run_rng

_local = threading.local()


def run_id(draw: int, reference: str, controller: str) -> str:
    """The key of a run in the records: ``"000042/line/sliding_mode"``."""
    return f"{draw:06d}/{reference}/{controller}"


@functools.cache
def reference(name: str):
    """The Section 5.2 reference ``"line"`` or ``"circle"`` (from ``sliding_mode.make_references``)."""
    from ..experiments.sliding_mode import make_references

    return make_references()[name]


def build_controller(cspec, est, ref):
    """The controller of a :class:`~mm_dyn.studies.spec.ControllerSpec` on the robot ``est``.

    Sliding mode takes its η and boundary layer from the rules of
    :func:`mm_dyn.experiments.sliding_mode.sliding_mode_settings`, evaluated at rest on the reference.
    """
    from mm_dyn.controllers import ComputedTorqueController, SlidingModeController

    from ..experiments.sliding_mode import SETTINGS, sliding_mode_settings

    s = cspec.settings
    lam = SETTINGS["lambda_1_per_s"] if s.get("lam") is None else s["lam"]
    model = s.get("model") or "full"
    if cspec.kind == "computed_torque":
        return ComputedTorqueController(est, ref, lam, model=model)
    q0 = est.neutral()
    q0[est.independent_indices] = ref.position(0.0)
    unc = dict(SETTINGS["uncertainty"])
    if s.get("uncertainty_inertial") is not None:
        unc["inertial"] = float(s["uncertainty_inertial"])
    if s.get("uncertainty_damping") is not None:
        unc["damping"] = float(s["uncertainty_damping"])
    sm = sliding_mode_settings(
        est,
        ref,
        q0,
        lam=lam,
        uncertainty=unc,
        eta_acceleration=s.get("eta_acceleration"),
        bandwidth=s.get("boundary_layer_bandwidth"),
    )
    return SlidingModeController(
        est, ref, lam, uncertainty=sm["uncertainty"], eta=sm["eta"], boundary_layer=sm["boundary_layer"], model=model
    )


def _copy(robot):
    from ..robot import MobileManipulator

    out = MobileManipulator(
        robot.name,
        robot.model.copy(),
        robot.platform,
        {w.joint: w.radius for w in robot.wheels},
        robot.end_effector,
        source=robot.source,
    )
    out.damping = robot.damping
    return out


def _nominal(spec_json: str):
    """(spec, resolved conditions, nominal plant, nominal model) of this thread, built once.

    The robots are kept by their description, not by the whole study: a worker that runs a
    study extended by more samples, or another study of the same robots, builds none again.
    The nominal robots are never edited (every run works on copies).
    """
    cache = getattr(_local, "cache", None)
    if cache is None:
        cache = _local.cache = {"studies": {}, "robots": {}}
    studies, robots = cache["studies"], cache["robots"]
    if spec_json not in studies:
        import json

        from .spec import StudySpec

        spec = StudySpec.from_dict(json.loads(spec_json))
        for description in (spec.plant, spec.model):
            if description not in robots:
                if len(robots) > 8:
                    robots.clear()
                robots[description] = description.build()
        plant, model = robots[spec.plant], robots[spec.model]
        if len(studies) > 4:
            studies.clear()
        studies[spec_json] = (spec, spec.resolve(plant), plant, model)
    return studies[spec_json]


def ground_record(traj) -> dict:
    """The run's ground-force figures for its record (module docstring), from ``traj.ground``."""
    from ..experiments._report import ground_metrics

    m = ground_metrics(traj)
    nan = float("nan")
    return {
        "min_tip_over_margin_m": nan if m["min_tip_over_margin_m"] is None else m["min_tip_over_margin_m"],
        "max_friction_utilisation": nan if m["max_friction_utilisation"] is None else m["max_friction_utilisation"],
        "min_normal_N": nan if m["min_normal_N"] is None else m["min_normal_N"],
        "ground_contact": m.get("ground_contact", ""),
    }


def draw_conditions(conditions, seed: int, draw: int) -> dict[str, float]:
    """The values of every condition for one draw (labels in condition order)."""
    rng = run_rng(seed, draw)
    values: dict[str, float] = {}
    for cond in conditions:
        values.update(cond.draw(rng))
    return values


def run_one(spec_json: str, draw: int, reference_name: str, controller_name: str) -> dict:
    """Simulate one run and return its record (never raises for a failing run).

    Args:
        spec_json: :meth:`StudySpec.to_json` of the study.
        draw: Index i of the draw of the conditions.
        reference_name: One of the study's references.
        controller_name: One of the study's controller names.

    Returns:
        A flat dict: keys, conditions (``scale.*``, ``payload.*``, ``initial_offset.*``),
        ``status`` ("ok", "diverged", "error"), ``diverged``, ``error`` and the metrics.
    """
    from ..simulation import simulate
    from .conditions import apply_conditions

    spec, conditions, plant0, model0 = _nominal(spec_json)
    rec: dict = {
        "run_id": run_id(draw, reference_name, controller_name),
        "draw": int(draw),
        "reference": reference_name,
        "controller": controller_name,
        "seed": int(spec.seed),
    }
    values = draw_conditions(conditions, spec.seed, draw)
    rec.update(values)
    rec.update({"status": "ok", "diverged": False, "error_type": "", "error": "", "t_end_s": spec.t_final})
    start = time.perf_counter()
    try:
        plant, est = _copy(plant0), _copy(model0)
        offset = apply_conditions(plant, conditions, values)
        ref = reference(reference_name)
        cspec = next(c for c in spec.controllers if c.name == controller_name)
        ctrl = build_controller(cspec, est, ref)
        idx = est.independent_indices
        q0 = est.neutral()
        q0[idx] = ref.position(0.0) + offset
        with np.errstate(over="ignore", invalid="ignore"):  # a blow-up is reported as "diverged"
            traj = simulate(plant, ctrl, q0, np.zeros(est.nv), spec.t_final, spec.dt)
        qd = ref.position(traj.t)
        q_err = traj.q[:, idx] - qd
        q_des = np.tile(est.neutral(), (len(traj.t), 1))
        q_des[:, idx] = qd
        ee_des = np.array([plant.end_effector_position(q) for q in q_des])
        ee_err = np.linalg.norm(traj.ee_position - ee_des, axis=1)
        rec["ee_rms_m"] = rms(ee_err)
        rec["ee_max_m"] = vmax(ee_err)
        for j, n in enumerate(est.reduced_velocity_names):
            rec[f"joint_rms.{n}"] = rms(q_err[:, j])
        for j, n in enumerate(est.reduced_velocity_names):
            rec[f"joint_max.{n}"] = vmax(q_err[:, j])
        rec["tau_peak_Nm"] = float(np.max(np.abs(traj.tau)))
        rec["tau_rms_Nm"] = rms(traj.tau)
        rec["slip_max_m_per_s"] = vmax(traj.constraint_violation())
        rec["wall_time_s"] = traj.wall_time
        rec.update(ground_record(traj))
        if rec["ee_max_m"] > spec.divergence_ee_error_m:
            rec.update(
                status="diverged",
                diverged=True,
                error=f"end-effector error {rec['ee_max_m']:.3g} m > divergence_ee_error_m = "
                f"{spec.divergence_ee_error_m:g} m",
            )
    except SimulationError as exc:
        rec.update(status="diverged", diverged=True, error_type=type(exc).__name__, error=str(exc), t_end_s=exc.time)
        rec["wall_time_s"] = time.perf_counter() - start
    except Exception as exc:  # a failing run is a record, never a lost row
        last = traceback.extract_tb(exc.__traceback__)[-1]
        rec.update(
            status="error",
            error_type=type(exc).__name__,
            error=f"{exc} (at {last.filename.rsplit('/', 1)[-1]}:{last.lineno})",
            t_end_s=float("nan"),
        )
        rec["wall_time_s"] = time.perf_counter() - start
    return rec


__all__ = ["build_controller", "draw_conditions", "ground_record", "reference", "run_id", "run_one"]
