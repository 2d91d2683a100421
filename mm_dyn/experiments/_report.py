"""What every experiment shares: metrics of closed-loop runs, claims, tables, figures, metrics.json, HTML.

Definitions used in every ``metrics.json``:

- RMS of a signal e(t) sampled on the simulation grid: sqrt(mean_t |e(t)|²), with |·| the
  Euclidean norm for vectors (end-effector position error [m], output error [m]);
- maximum: max_t |e(t)|;
- peak torque: max over time and inputs of |τ_i(t)| [N·m]; RMS torque: sqrt(mean_t |τ(t)|²) [N·m].
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np


def rms(x: np.ndarray) -> float:
    """sqrt(mean over time of |x(t)|²); x of shape (N,) or (N, d)."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        return float(np.sqrt(np.mean(x * x)))
    return float(np.sqrt(np.mean(np.sum(x * x, axis=1))))


def vmax(x: np.ndarray) -> float:
    """max over time of |x(t)|; x of shape (N,) or (N, d)."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        return float(np.max(np.abs(x)))
    return float(np.max(np.linalg.norm(x, axis=1)))


def torque_metrics(tau: np.ndarray, names: Sequence[str]) -> dict:
    """Peak and RMS torque [N·m], overall and per input."""
    tau = np.asarray(tau, dtype=float)
    return {
        "tau_peak_Nm": float(np.max(np.abs(tau))),
        "tau_rms_Nm": rms(tau),
        "tau_peak_per_input_Nm": {n: float(np.max(np.abs(tau[:, i]))) for i, n in enumerate(names)},
        "tau_rms_per_input_Nm": {n: rms(tau[:, i]) for i, n in enumerate(names)},
    }


def tracking_metrics(ee_error: np.ndarray, trajectory, input_names: Sequence[str]) -> dict:
    """The figures every closed-loop run reports.

    Args:
        ee_error: |end-effector position error| at the samples, shape (N,) [m].
        trajectory: The :class:`~mm_dyn.Trajectory` of the run.
        input_names: Names of the inputs (the columns of ``trajectory.tau``).

    Returns:
        ``ee_rms_m``, ``ee_max_m`` [m], the :func:`torque_metrics` [N·m], ``max_slip_m_per_s``
        (largest |A(q) q'| along the run), ``wall_time_s`` [s] and the :func:`ground_metrics`.
    """
    slip = trajectory.constraint_violation()
    return {
        "ee_rms_m": rms(ee_error),
        "ee_max_m": vmax(ee_error),
        **torque_metrics(trajectory.tau, input_names),
        "max_slip_m_per_s": float(np.abs(slip).max()) if slip.size else 0.0,
        "wall_time_s": trajectory.wall_time,
        **ground_metrics(trajectory),
    }


def ground_metrics(trajectory) -> dict:
    """Tip-over and slip figures of a run (:mod:`mm_dyn.contact`), from the ground forces at every sample.

    Returns:
        ``min_tip_over_margin_m`` (smallest signed distance from the ZMP to the support polygon's
        edge [m]; negative: the robot tips), ``max_friction_utilisation`` (largest |f_t| / (μ N) of any
        wheel [-]; above 1 it slips; inf where a lifted wheel would have to carry traction),
        ``min_normal_N`` (smallest wheel load [N]; negative: a wheel lifts) and ``friction_coefficient``;
        None values and a ``ground_contact`` reason where the robot has no support polygon.
    """
    from ..exceptions import PlatformError  # noqa: PLC0415

    try:
        g = trajectory.ground
    except PlatformError as exc:
        return {
            "min_tip_over_margin_m": None,
            "max_friction_utilisation": None,
            "min_normal_N": None,
            "ground_contact": str(exc),
        }
    return {
        "min_tip_over_margin_m": g.min_tip_over_margin,
        "max_friction_utilisation": g.max_friction_utilisation,
        "min_normal_N": g.min_normal,
        "friction_coefficient": float(np.max(g.forces[0].friction_coefficient)) if g.forces else None,
    }


def motion_ground_metrics(trajectory) -> dict:
    """:func:`ground_metrics` of a motion without inputs (a kinematic plan's :class:`~mm_dyn.Trajectory`).

    The accelerations are finite differences of v over the samples and the inputs those that
    produce them (:func:`mm_dyn.contact.series.ground_series_of_motion`): the loads of executing the
    plan exactly, without external forces.
    """
    from ..contact.series import ground_series_of_motion  # noqa: PLC0415
    from ..exceptions import PlatformError  # noqa: PLC0415

    try:
        series = ground_series_of_motion(trajectory.robot, trajectory.t, trajectory.q, trajectory.v)
    except PlatformError as exc:
        return {"min_tip_over_margin_m": None, "max_friction_utilisation": None, "ground_contact": str(exc)}
    return {
        "min_tip_over_margin_m": series.min_tip_over_margin,
        "max_friction_utilisation": series.max_friction_utilisation,
        "min_normal_N": series.min_normal,
    }


#: Table columns of :func:`ground_columns`.
GROUND_HEADER: tuple[str, str] = ("min tip margin [cm]", "max friction use [-]")


def ground_columns(metrics: dict) -> list:
    """The run's minimum tip-over margin [cm] and maximum friction utilisation, for a table row."""
    margin, util = metrics.get("min_tip_over_margin_m"), metrics.get("max_friction_utilisation")
    return [
        "n/a" if margin is None else float(margin) * 100.0,
        "n/a" if util is None else ("inf" if not math.isfinite(util) else float(util)),
    ]


def claim(name: str, numerator: float, denominator: float, threshold: float, what: str) -> dict:
    """A claim entry: ratio = numerator / denominator, passes when ratio ≥ threshold."""
    ratio = numerator / denominator if denominator > 0 else math.inf
    return {
        "claim": name,
        "ratio": ratio,
        "threshold": threshold,
        "pass": bool(ratio >= threshold),
        "numerator": numerator,
        "denominator": denominator,
        "what": what,
    }


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    return obj


def write_metrics(out_dir: Path, metrics: dict) -> Path:
    """Write ``out_dir/metrics.json`` (numpy values converted) and return its path."""
    path = out_dir / "metrics.json"
    path.write_text(json.dumps(_jsonable(metrics), indent=2))
    return path


def format_table(header: Sequence[str], rows: Sequence[Sequence], title: str = "") -> str:
    """A plain-text table; floats in compact scientific or fixed notation."""

    def fmt(x):
        if isinstance(x, bool):
            return "yes" if x else "NO"
        if isinstance(x, float | np.floating):
            ax = abs(float(x))
            if ax != 0.0 and (ax < 1e-3 or ax >= 1e4):
                return f"{float(x):.3e}"
            return f"{float(x):.4f}"
        return str(x)

    cells = [[fmt(c) for c in r] for r in rows]
    widths = [max(len(h), *(len(r[i]) for r in cells)) for i, h in enumerate(header)]
    line = "  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))
    out = [title] if title else []
    out += [line, "-" * len(line)]
    out += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    return "\n".join(out)


def print_claims(claims: Sequence[dict]) -> None:
    """Print the claims made by :func:`claim` as a table (after a blank line)."""
    print()
    print(
        format_table(
            ["claim", "ratio", "threshold", "pass"],
            [[c["claim"], c["ratio"], c["threshold"], c["pass"]] for c in claims],
        )
    )


def pyplot():
    """matplotlib.pyplot; with the non-interactive Agg backend unless pyplot is in use already.

    A script or ``mm-dyn reproduce`` gets Agg (no window, no display needed); in a
    notebook, where pyplot was imported with the inline backend, that backend is kept,
    so the user's own figures still show (the experiments' figures are saved and closed).
    """
    import sys

    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path, dpi: int = 110) -> Path:
    """Lay out as ``Figure.tight_layout`` does, save as PNG and close a matplotlib figure; returns ``path``.

    The subplot parameters come from ``TightLayoutEngine().execute(fig)``, which sets them without
    leaving a layout engine on the figure. ``Figure.tight_layout`` leaves a placeholder engine, and with
    any engine ``savefig`` lays the whole figure out once more before drawing it, for the same PNG bytes
    (29-42 % of the save of a 2×3 semilog figure; 10-15 % over the quick experiments' figures).
    """
    from matplotlib.layout_engine import TightLayoutEngine

    TightLayoutEngine().execute(fig)
    fig.savefig(path, dpi=dpi)
    fig.clf()
    pyplot().close(fig)
    return Path(path)


def export_animation(robot, trajectory, path: Path, reference) -> Path | None:
    """Write an HTML animation with mm_dyn.viz; None (with a printed note) where meshcat is missing."""
    from mm_dyn import viz

    try:
        return viz.export_html(robot, trajectory, path, reference=reference)
    except viz.MeshcatUnavailableError as exc:
        print(f"note: HTML animation skipped ({exc})")
        return None


__all__ = [
    "GROUND_HEADER",
    "claim",
    "export_animation",
    "format_table",
    "ground_columns",
    "ground_metrics",
    "motion_ground_metrics",
    "print_claims",
    "pyplot",
    "rms",
    "save_figure",
    "torque_metrics",
    "tracking_metrics",
    "vmax",
    "write_metrics",
]
