"""Ground forces on steered and skid-steer bases: Newton–Euler balance and a KKT solve of the test's own."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import mm_dyn
from tests.conftest import make_robot

STEERED = ("car_2dof", "swerve_2dof", "pr2_base_2dof")
Z = np.array([0.0, 0.0, 1.0])


def skid_steer_robot() -> mm_dyn.MobileManipulator:
    platform = mm_dyn.SkidSteer(
        ["wheel_front_left_joint", "wheel_rear_left_joint"], ["wheel_front_right_joint", "wheel_rear_right_joint"]
    )
    return mm_dyn.load("mecanum_5dof", platform=platform)


def random_state(robot, rng):
    q = robot.random_configuration(rng)
    return q, rng.normal(size=robot.nv), rng.normal(size=robot.nu) * 5.0


def wheel_specs(robot):
    """(name, joint id, index, radius) of every wheel on the floor: fixed ones, then each steered wheel."""
    out = [(w.joint, w.joint_id, w.index, w.radius) for w in robot.constraint.wheels]
    for s in robot.constraint.steered:
        out += list(zip(s.wheels, s.wheel_ids, s.wheel_indices, s.radius, strict=True))
    return out


def kinematics(robot, q):
    model = robot.model
    data = model.createData()
    pin.computeJointJacobians(model, data, robot.to_pinocchio(q))
    return model, data


def axle_line(model, data, jid, idx):
    """(wheel centre, unit axle) in the world from the joint's placement and its Jacobian's spin column."""
    J = pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)
    return data.oMi[jid].translation.copy(), J[3:, idx] / np.linalg.norm(J[3:, idx])


def icr_conditions(robot, q):
    """g_k(q): z of (ICR - p_k) × a_k for each coordinated steered wheel k, the ICR where two defining axles meet.

    The test's own condition (the library's is a determinant of line coordinates): it vanishes on the
    same configurations, so its gradient spans the same rows and gives the same floor forces.
    """
    model, data = kinematics(robot, q)
    cons = robot.constraint
    lines = [axle_line(model, data, w.joint_id, w.index) for w in cons.wheels[:1]]
    lines += [axle_line(model, data, s.wheel_ids[0], s.wheel_indices[0]) for s in cons.steered if s.independent]
    (p1, a1), (p2, a2) = lines[:2]
    # p1 + s a1 = p2 + t a2 in the plane
    s_t = np.linalg.solve(np.column_stack([a1[:2], -a2[:2]]), (p2 - p1)[:2])
    icr = p1 + s_t[0] * a1
    out = []
    for s in cons.steered:
        if not s.independent:
            p, a = axle_line(model, data, s.wheel_ids[0], s.wheel_indices[0])
            out.append(np.cross(icr - p, a)[2])
    return np.array(out)


def contact_rows(robot, q, qdot=None):
    """Rows per wheel (t, a) from Pinocchio's Jacobians, then the ICR rows ∇g (central differences).

    With ``qdot``: also Ṙ q' (the contact rows' by differences along q', the ICR rows' as g's second
    difference along q').
    """
    model, data = kinematics(robot, q)
    rows, labels = [], []
    for name, jid, idx, radius in wheel_specs(robot):
        J = pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)
        axle = J[3:, idx] / np.linalg.norm(J[3:, idx])
        Jc = J[:3] + np.cross(J[3:].T, [0.0, 0.0, -radius]).T  # v + ω × (-r ẑ)
        for d in (np.cross(Z, axle), axle):
            rows.append(d @ Jc)
            labels.append((name, d))
    n_contact = len(rows)
    steer = [s.steer_index for s in robot.constraint.steered]
    h = 1e-6
    grad = np.zeros((len(icr_conditions(robot, q)), robot.n))
    for i in steer:
        e = np.zeros(robot.n)
        e[i] = h
        grad[:, i] = (icr_conditions(robot, q + e) - icr_conditions(robot, q - e)) / (2 * h)
    rows += list(grad)
    labels += [(None, None)] * len(grad)
    R = np.array(rows)
    if qdot is None:
        return R, labels
    eps = 1e-6
    drift = (contact_rows(robot, q + eps * qdot)[0] - contact_rows(robot, q - eps * qdot)[0]) @ qdot / (2 * eps)
    w = np.zeros(robot.n)
    w[steer] = qdot[steer]
    e2 = 1e-4
    g0 = icr_conditions(robot, q)
    drift[n_contact:] = (icr_conditions(robot, q + e2 * w) - 2 * g0 + icr_conditions(robot, q - e2 * w)) / e2**2
    return R, labels, drift


def centroidal_check(robot, q, v, tau, g):
    model = robot.model
    data = model.createData()
    mass = pin.computeTotalMass(model)
    qdd = robot.constrained_acceleration(q, v, tau)
    pin.computeCentroidalMomentumTimeVariation(model, data, robot.to_pinocchio(q), robot.qdot(q, v), qdd)
    com = np.array(data.com[0])
    wrench = g.tangential + np.outer(g.normal, Z)
    scale = mass * 9.81
    force_ref = np.array(data.dhg.linear) - mass * model.gravity.linear
    assert np.abs(wrench.sum(axis=0) - force_ref).max() <= 1e-9 * scale
    assert np.abs(np.cross(g.points - com, wrench).sum(axis=0) - np.array(data.dhg.angular)).max() <= 1e-9 * scale


@pytest.mark.parametrize("name", STEERED)
def test_steered_contact_wrench_is_the_momentum_rate_minus_gravity(name):
    robot = make_robot(name)
    rng = np.random.default_rng(5)
    for _ in range(2):
        q, v, tau = random_state(robot, rng)
        g = robot.ground_forces(q, v, tau)
        assert set(g.kinds) == {"steered"} | ({"conventional"} if robot.constraint.wheels else set())
        centroidal_check(robot, q, v, tau, g)


@pytest.mark.parametrize("name", STEERED)
def test_steered_tangential_forces_are_the_multipliers_of_a_kkt_solve(name):
    """[M -Rᵀ; R 0] [q''; λ] = [E τ - h - D q'; -Ṙ q'], rows per wheel and the ICR rows, minimum-norm λ.

    A coordinated wheel's lateral row is implied by the others and the ICR condition, a module's two
    lateral rows coincide: the minimum norm splits those forces, as the library's per-contact solve does.
    """
    robot = make_robot(name)
    rng = np.random.default_rng(11)
    q, v, tau = random_state(robot, rng)
    qdot = robot.qdot(q, v)
    R, labels, drift = contact_rows(robot, q, qdot)
    M = robot.mass_matrix(q)
    h = robot.bias_forces(q, qdot)
    Etau = np.zeros(robot.n)
    Etau[robot.input_indices] = tau
    k = len(R)
    kkt = np.block([[M, -R.T], [R, np.zeros((k, k))]])
    sol = np.linalg.lstsq(kkt, np.concatenate([Etau - h, -drift]), rcond=None)[0]
    qdd, lam = sol[: robot.n], sol[robot.n :]
    # the test's rows give the library's motion (its steered constraint, a second implementation)
    assert np.abs(qdd - robot.constrained_acceleration(q, v, tau)).max() <= 1e-6 * max(1.0, np.abs(qdd).max())
    g = robot.ground_forces(q, v, tau)
    scale = max(1.0, np.abs(lam).max())
    for i, name_i in enumerate(g.names):
        mine = [j for j, (n, _) in enumerate(labels) if n == name_i]
        assert len(mine) == 2
        f_ref = lam[mine[0]] * labels[mine[0]][1] + lam[mine[1]] * labels[mine[1]][1]
        assert np.abs(g.tangential[i] - f_ref).max() <= 1e-6 * scale
        assert g.longitudinal[i] == pytest.approx(lam[mine[0]], abs=1e-6 * scale)
        assert g.lateral[i] == pytest.approx(lam[mine[1]], abs=1e-6 * scale)


def test_skid_steer_forces_balance_and_are_the_minimum_norm_split():
    """Skid steer (ICR approximation): the exact net wrench, split over the wheels' (t, a) rows by minimum norm."""
    robot = skid_steer_robot()
    rng = np.random.default_rng(3)
    q, v, tau = random_state(robot, rng)
    g = robot.ground_forces(q, v, tau)
    centroidal_check(robot, q, v, tau, g)
    # R_cᵀ λ = M q'' + h - E τ on the rows' columns, λ orthogonal to the null space of R_cᵀ (minimum norm)
    model, data = kinematics(robot, q)
    rows, dirs = [], []
    for w in robot.constraint.wheels:
        J = pin.getJointJacobian(model, data, w.joint_id, pin.LOCAL_WORLD_ALIGNED)
        axle = J[3:, w.index] / np.linalg.norm(J[3:, w.index])
        Jc = J[:3] + np.cross(J[3:].T, [0.0, 0.0, -w.radius]).T
        for d in (np.cross(Z, axle), axle):
            rows.append(d @ Jc)
            dirs.append(d)
    Rc = np.array(rows)
    qdot = robot.qdot(q, v)
    r = robot.mass_matrix(q) @ robot.constrained_acceleration(q, v, tau) + robot.bias_forces(q, qdot)
    r[robot.input_indices] -= tau
    lam = np.ravel(np.column_stack([g.longitudinal[:4], g.lateral[:4]]))
    assert np.abs(Rc.T @ lam - r).max() <= 1e-9 * max(1.0, np.abs(r).max())
    null = np.linalg.svd(Rc.T)[2][np.linalg.matrix_rank(Rc) :]
    assert np.abs(null @ lam).max() <= 1e-9 * max(1.0, np.abs(lam).max())
