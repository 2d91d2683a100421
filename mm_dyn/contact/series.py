"""Ground forces along a :class:`~mm_dyn.simulation.Trajectory`, and a figure of them.

:class:`GroundSeries` holds, per sample of a run, what :meth:`~mm_dyn.MobileManipulator.ground_forces`
gives at (q, v, τ): the normal loads, the ZMP, the signed tip-over margin, the friction
utilisation, the force-angle measure. :func:`plot_stability` draws the ZMP path in the
support polygon (platform frame), the margin and the utilisation over time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .ground_forces import GroundForces


@dataclass(frozen=True)
class GroundSeries:
    """Ground forces along a run of N samples over m contacts.

    Attributes:
        names: Contact names, m of them.
        t: Times [s], shape (N,).
        forces: The :class:`~mm_dyn.contact.GroundForces` of each sample.
        normal: Normal forces, shape (N, m) [N].
        zmp: Zero-moment points, shape (N, 3) [m] (world).
        zmp_platform: Zero-moment points in the platform frame (x, y), shape (N, 2) [m].
        tip_over_margin: Signed margins, shape (N,) [m] (negative: tipping).
        friction_utilisation: |f_t| / (μ N), shape (N, m) [-].
        pose: Platform pose (x, y, phi), shape (N, 3) [m, rad].
    """

    names: tuple[str, ...]
    t: np.ndarray
    forces: tuple[GroundForces, ...]
    normal: np.ndarray
    zmp: np.ndarray
    zmp_platform: np.ndarray
    tip_over_margin: np.ndarray
    friction_utilisation: np.ndarray
    pose: np.ndarray

    @property
    def force_angle_measure(self) -> np.ndarray:
        """Force-angle measure β at every sample, shape (N,) [N·m] (computed on each access)."""
        return np.array([g.force_angle_measure for g in self.forces])

    def to_platform(self, points: np.ndarray, i: int) -> np.ndarray:
        """World points (k, 2 or 3) of sample i in its platform frame (x, y), shape (k, 2) [m]."""
        x, y, phi = self.pose[i]
        d = np.asarray(points)[:, :2] - (x, y)
        c, s = np.cos(phi), np.sin(phi)
        return np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])

    @property
    def min_tip_over_margin(self) -> float:
        """The smallest tip-over margin along the run [m]."""
        return float(self.tip_over_margin.min())

    @property
    def max_friction_utilisation(self) -> float:
        """The largest friction utilisation of any contact along the run [-]."""
        return float(self.friction_utilisation.max())

    @property
    def min_normal(self) -> float:
        """The smallest normal force of any contact along the run [N]."""
        return float(self.normal.min())


def ground_series(robot, t, q, v, tau) -> GroundSeries:
    """:class:`GroundSeries` of the samples (t_i, q_i, v_i, τ_i), shapes (N,), (N, n), (N, nv), (N, nu)."""
    forces = tuple(robot.ground_forces(qi, vi, ti) for qi, vi, ti in zip(q, v, tau, strict=True))
    return _series(forces, np.asarray(t, dtype=float), np.asarray(q, dtype=float))


def _series(forces, t: np.ndarray, q: np.ndarray) -> GroundSeries:
    zmp = np.array([g.zmp for g in forces]).reshape(-1, 3)
    d = zmp[:, :2] - q[:, :2]
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    zmp_p = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])
    return GroundSeries(
        names=forces[0].names if forces else (),
        t=t,
        forces=forces,
        normal=np.array([g.normal for g in forces]),
        zmp=zmp,
        zmp_platform=zmp_p,
        tip_over_margin=np.array([g.tip_over_margin for g in forces]),
        friction_utilisation=np.array([g.utilisation for g in forces]),
        pose=q[:, :3].copy(),
    )


def ground_series_of_motion(robot, t, q, v) -> GroundSeries:
    """:class:`GroundSeries` of a motion without inputs (a kinematic plan): v' by finite differences.

    v' is ``numpy.gradient`` of v over t (second order at interior and end samples), and τ the
    inputs that produce it (:meth:`~mm_dyn.MobileManipulator.inverse_dynamics`), so the loads are
    those of executing the motion exactly. Times must increase strictly.
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    vdot = np.gradient(v, t, axis=0, edge_order=2) if len(t) > 2 else np.zeros_like(v)
    forces = tuple(robot.ground_forces(qi, vi, vdot=ai) for qi, vi, ai in zip(q, v, vdot, strict=True))
    return _series(forces, t, np.asarray(q, dtype=float))


def plot_stability(series: GroundSeries, *, title: str = "", axes=None):
    """ZMP path in the support polygon (platform frame), tip-over margin and friction utilisation over time.

    Args:
        series: The run's :class:`GroundSeries`.
        title: Figure title.
        axes: Three matplotlib axes to draw on; None makes a figure.

    Returns:
        The matplotlib figure.
    """
    from ..experiments._report import pyplot  # noqa: PLC0415 (matplotlib only when plotting)

    plt = pyplot()
    if axes is None:
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    else:
        fig = axes[0].figure
    ax_p, ax_m, ax_u = axes
    g0 = series.forces[0]
    pts = series.to_platform(g0.points, 0)  # casters swivel: their points at the first sample
    hull = np.append(g0.polygon_contacts, g0.polygon_contacts[0])
    ax_p.plot(pts[hull, 0], pts[hull, 1], "k-", lw=1.2, label="support polygon")
    ax_p.plot(pts[:, 0], pts[:, 1], "ko", ms=4)
    worst = int(np.argmin(series.tip_over_margin))
    gw = series.forces[worst]
    if worst and np.abs(series.to_platform(gw.points, worst) - pts).max() > 1e-9:  # casters moved the polygon
        pw = series.to_platform(gw.points, worst)
        hw = np.append(gw.polygon_contacts, gw.polygon_contacts[0])
        ax_p.plot(pw[hw, 0], pw[hw, 1], "k--", lw=0.8, label=f"polygon at t = {series.t[worst]:.2f} s")
    ax_p.plot(series.zmp_platform[:, 0], series.zmp_platform[:, 1], "-", color="tab:red", lw=1.2, label="ZMP")
    ax_p.set_aspect("equal")
    ax_p.set_xlabel("x platform [m]")
    ax_p.set_ylabel("y platform [m]")
    ax_p.legend(fontsize=8, loc="best")
    ax_m.plot(series.t, series.tip_over_margin * 100, color="tab:blue")
    ax_m.axhline(0.0, color="k", lw=0.8)
    ax_m.set_xlabel("t [s]")
    ax_m.set_ylabel("tip-over margin [cm]")
    for j, name in enumerate(series.names):
        if np.any(series.friction_utilisation[:, j] > 0):
            ax_u.plot(series.t, np.minimum(series.friction_utilisation[:, j], 5.0), lw=1, label=name)
    ax_u.axhline(1.0, color="k", lw=0.8, ls="--")
    ax_u.set_xlabel("t [s]")
    ax_u.set_ylabel("utilisation |f_t|/(μN) [-] (clipped at 5)")
    ax_u.legend(fontsize=7, loc="best")
    if title:
        fig.suptitle(title)
    return fig
