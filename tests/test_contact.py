"""Ground forces (mm_dyn.contact): Newton–Euler balance, exact cases, a KKT solve of the test's own, bad input."""

from __future__ import annotations

import functools
import math

import numpy as np
import pinocchio as pin
import pytest

import mm_dyn
from mm_dyn.exceptions import FrameNotFoundError, InvalidArgumentError, MmDynError, PlatformError
from tests.conftest import make_robot


@functools.cache
def tiago_dual() -> mm_dyn.MobileManipulator:
    path, dirs = mm_dyn.example_robot_data_urdf("tiago_dual")
    casters = [
        mm_dyn.Caster(f"caster_{s}_1_joint", f"caster_{s}_2_joint")
        for s in ("back_left", "back_right", "front_left", "front_right")
    ]
    return mm_dyn.load(
        path,
        mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint", casters=casters),
        "arm_left_tool_link",
        package_dirs=dirs,
        locked_joints=["suspension_*", "hand_*"],
    )


def robot_named(name: str) -> mm_dyn.MobileManipulator:
    if name == "tiago_dual":
        return tiago_dual()
    return make_robot(name)  # cached: loading takes a while


NE_ROBOTS = (
    "planar_2dof",
    "omni_3dof",
    "omni_3dof_real",
    "omni_platform",
    "mecanum_5dof",
    "caster_2dof",
    "tiago",
    "tiago_dual",
)


def random_state(robot, rng):
    q = robot.random_configuration(rng)
    v = rng.normal(size=robot.nv)
    tau = rng.normal(size=robot.nu) * 5.0
    return q, v, tau


@pytest.mark.parametrize("name", NE_ROBOTS)
def test_contact_wrench_is_the_momentum_rate_minus_gravity(name):
    """Σ (f_t,i + N_i ẑ) and Σ (p_i - c) × (...) equal Pinocchio's centroidal momentum rate minus gravity."""
    robot = robot_named(name)
    rng = np.random.default_rng(7)
    model = robot.model
    data = model.createData()
    mass = pin.computeTotalMass(model)
    for _ in range(2):
        q, v, tau = random_state(robot, rng)
        g = robot.ground_forces(q, v, tau)
        qdd = robot.constrained_acceleration(q, v, tau)
        pin.computeCentroidalMomentumTimeVariation(model, data, robot.to_pinocchio(q), robot.qdot(q, v), qdd)
        com = np.array(data.com[0])
        force_ref = np.array(data.dhg.linear) - mass * model.gravity.linear
        moment_ref = np.array(data.dhg.angular)  # about the centre of mass
        wrench = g.tangential + np.outer(g.normal, [0.0, 0.0, 1.0])
        force = wrench.sum(axis=0)
        moment = np.cross(g.points - com, wrench).sum(axis=0)
        scale = mass * 9.81
        assert np.abs(force - force_ref).max() <= 1e-9 * scale
        assert np.abs(moment - moment_ref).max() <= 1e-9 * scale * 1.0
        assert np.abs(g.force - force_ref).max() <= 1e-9 * scale
        assert np.abs(g.com - com).max() <= 1e-12
        # the ZMP is the centre of pressure of the normal forces
        zmp = (g.normal[:, None] * g.points).sum(axis=0) / g.normal.sum()
        assert np.abs(zmp[:2] - g.zmp[:2]).max() <= 1e-9
        assert np.allclose(g.points[:, 2], g.zmp[2])


@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof_real", "mecanum_5dof", "tiago"])
def test_free_flyer_multipliers_equal_the_full_model_rnea(name, monkeypatch):
    """The bolted-contact path (free-flyer KKT multipliers, compiled or NumPy) equals the full model's RNEA form."""
    robot = robot_named(name)
    gm = robot._ground()
    assert gm._ff is not None
    rng = np.random.default_rng(11)
    for _ in range(3):
        q, v, tau = random_state(robot, rng)
        fast = robot.ground_forces(q, v, tau)
        monkeypatch.setattr(gm, "_kernel", not gm._kernel)  # the other of the kernel and its NumPy code
        other = robot.ground_forces(q, v, tau)
        monkeypatch.setattr(gm, "_ff", None)  # the full model: v' from forward_dynamics, then RNEA and W r
        ref = robot.ground_forces(q, v, tau)
        monkeypatch.undo()
        scale = max(1.0, np.abs(ref.wrench_and_zmp).max())
        for g in (fast, other):
            assert np.abs(g.wrench_and_zmp - ref.wrench_and_zmp).max() <= 1e-10 * scale
            for attr in ("normal", "longitudinal", "lateral"):
                assert np.abs(getattr(g, attr) - getattr(ref, attr)).max() <= 1e-10 * scale
            finite = np.isfinite(ref.utilisation)
            assert np.array_equal(np.isfinite(g.utilisation), finite)
            assert np.allclose(g.utilisation[finite], ref.utilisation[finite], rtol=1e-9, atol=1e-12)


def test_at_rest_the_lever_rule_and_the_com_projection():
    """Three contacts at rest: N_i = m g × the barycentric coordinates of the CoM's floor projection."""
    robot = make_robot("omni_3dof")
    q = robot.random_configuration(3)
    v = np.zeros(robot.nv)
    g = robot.ground_forces(q, v, vdot=np.zeros(robot.nv))
    mass = pin.computeTotalMass(robot.model)
    com = pin.centerOfMass(robot.model, robot.model.createData(), robot.to_pinocchio(q))
    assert np.abs(g.zmp[:2] - com[:2]).max() <= 1e-12
    xy = g.points[:, :2]
    bary = np.linalg.solve(np.vstack([np.ones(3), xy.T]), np.array([1.0, com[0], com[1]]))
    w = mass * 9.81
    assert np.abs(g.normal - w * bary).max() <= 1e-9 * w
    assert np.abs(g.tangential).max() <= 1e-9 * w
    # the force-angle measure at rest: θ_i = atan(δ_i / h), β_i = θ_i δ_i m g (δ_i: distance to edge i)
    h = com[2] - g.zmp[2]
    verts = g.polygon[:, :2]
    betas = []
    for i in range(len(verts)):
        a, b = verts[i], verts[(i + 1) % len(verts)]
        e = (b - a) / np.linalg.norm(b - a)
        r = com[:2] - a
        delta = float(e[0] * r[1] - e[1] * r[0])  # > 0: the projection is inside (counter-clockwise polygon)
        betas.append(math.atan2(delta, h) * abs(delta) * w)
    assert g.force_angle_measure == pytest.approx(min(betas), rel=1e-9)
    assert g.supported and g.tip_over_margin > 0


@pytest.mark.parametrize("sign", [-1.0, 1.0])
def test_braking_and_accelerating_tip_at_g_d_over_h(sign):
    """Pure translation at a: ZMP = c - (h/g) a; the margin reaches zero at a = g d / h (front or rear edge)."""
    robot = mm_dyn.load("mecanum_5dof")
    # wheels as point masses on their axles: translating, the robot is then one rigid body that does not rotate
    # (a spinning-up wheel's angular momentum would move the ZMP by I_w ω' / (m g))
    for w in robot.wheels:
        inertia = robot.model.inertias[w.joint_id]
        robot.model.inertias[w.joint_id] = pin.Inertia(inertia.mass, inertia.lever, np.zeros((3, 3)))
    robot.refresh()
    q = robot.neutral()
    q[robot.index("platform_yaw")] = 0.3
    v = np.zeros(robot.nv)
    phi = 0.3
    ex = np.array([math.cos(phi), math.sin(phi)])  # the platform's forward axis
    g0 = robot.ground_forces(q, v, vdot=np.zeros(robot.nv))
    com = g0.com
    h = com[2] - g0.zmp[2]
    grav = -robot.model.gravity.linear[2]
    along = (g0.points[:, :2] - com[:2]) @ ex
    # braking (a < 0 along ex) moves the ZMP forward to the front contact line, accelerating to the rear one
    d = along.max() if sign < 0 else -along.min()
    a_tip = sign * grav * d / h
    for scale, inside in ((0.5, True), (1.0, None), (1.05, False)):
        a = scale * a_tip
        vdot = np.zeros(robot.nv)
        vdot[:2] = a * ex
        g = robot.ground_forces(q, v, vdot=vdot)
        expected = com[:2] - h / grav * a * ex
        assert np.abs(g.zmp[:2] - expected).max() <= 1e-9
        if inside is None:
            assert abs(g.tip_over_margin) <= 1e-9
        else:
            assert (g.tip_over_margin > 0) == inside
            assert g.supported == inside
            assert (g.force_angle_measure > 0) == inside
            assert g.lifted.any() == (not inside)
    front = set(np.flatnonzero(np.abs(along - (along.max() if sign < 0 else along.min())) < 1e-9).tolist())
    assert set(g.critical_axis) == front
    assert set(g.margin_edge) == front


def contact_rows(robot, q):
    """The test's own rows: per wheel (t, a) or (u), per caster (t, a), from Pinocchio's joint Jacobians."""
    model = robot.model
    data = model.createData()
    qp = robot.to_pinocchio(q)
    pin.computeJointJacobians(model, data, qp)
    rows, labels = [], []
    specs = [(w.joint, w.joint_id, w.index, w.radius, w.roller_angle) for w in robot.wheels]
    specs += [(c.wheel, c.wheel_id, c.wheel_index, c.radius, None) for c in robot.casters]
    for name, jid, idx, radius, gamma in specs:
        J = pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)
        axle = J[3:, idx] / np.linalg.norm(J[3:, idx])
        Jc = J[:3] + np.cross(J[3:].T, [0.0, 0.0, -radius]).T  # v + ω × (-r ẑ)
        t = np.cross([0.0, 0.0, 1.0], axle)
        dirs = [t, axle] if gamma is None else [math.cos(gamma) * axle + math.sin(gamma) * t]
        for d in dirs:
            rows.append(d @ Jc)
            labels.append((name, d))
    for mj in robot.mimic_joints:
        r = np.zeros(robot.n)
        r[mj.index], r[mj.primary_index] = 1.0, -mj.multiplier
        rows.append(r)
        labels.append((mj.joint, None))
    return np.array(rows), labels


@pytest.mark.parametrize("name", ["planar_2dof", "mecanum_5dof", "caster_2dof"])
def test_tangential_forces_are_the_multipliers_of_a_kkt_solve(name):
    """[M -Rᵀ; R 0] [q''; λ] = [E τ - h - D q'; -Ṙ q'] (minimum-norm λ), rows per contact, Ṙ q' by differences."""
    robot = make_robot(name)
    rng = np.random.default_rng(11)
    q, v, tau = random_state(robot, rng)
    qdot = robot.qdot(q, v)
    R, labels = contact_rows(robot, q)
    eps = 1e-6
    drift = (contact_rows(robot, q + eps * qdot)[0] - contact_rows(robot, q - eps * qdot)[0]) @ qdot / (2 * eps)
    M = robot.mass_matrix(q)
    h = robot.bias_forces(q, qdot)
    Etau = np.zeros(robot.n)
    Etau[robot.input_indices] = tau
    k = len(R)
    kkt = np.block([[M, -R.T], [R, np.zeros((k, k))]])
    sol = np.linalg.lstsq(kkt, np.concatenate([Etau - h, -drift]), rcond=None)[0]
    qdd, lam = sol[: robot.n], sol[robot.n :]
    assert np.abs(qdd - robot.constrained_acceleration(q, v, tau)).max() <= 1e-6 * max(1.0, np.abs(qdd).max())
    g = robot.ground_forces(q, v, tau)
    scale = max(1.0, np.abs(lam).max())
    for i, name_i in enumerate(g.names):
        mine = [j for j, (n, _) in enumerate(labels) if n == name_i]
        if not mine:
            assert g.kinds[i] == "support"
            assert np.abs(g.tangential[i]).max() == 0.0
            continue
        f_ref = sum(lam[j] * labels[j][1] for j in mine)
        assert np.abs(g.tangential[i] - f_ref).max() <= 1e-6 * scale
        if len(mine) == 2:
            assert g.longitudinal[i] == pytest.approx(lam[mine[0]], abs=1e-6 * scale)
            assert g.lateral[i] == pytest.approx(lam[mine[1]], abs=1e-6 * scale)
        else:  # Swedish: nothing along the free roller direction ẑ × u
            u = labels[mine[0]][1]
            assert abs(g.tangential[i] @ np.cross([0.0, 0.0, 1.0], u)) <= 1e-12 * scale
            assert abs(np.linalg.norm(g.tangential[i]) - abs(lam[mine[0]])) <= 1e-6 * scale


def test_friction_utilisation_and_mu():
    robot = make_robot("mecanum_5dof")
    rng = np.random.default_rng(2)
    q, v, tau = random_state(robot, rng)
    g = robot.ground_forces(q, v, tau)
    assert np.all(g.friction_coefficient == mm_dyn.contact.DEFAULT_FRICTION_COEFFICIENT)
    per = {g.names[0]: 0.3}
    g2 = robot.ground_forces(q, v, tau, friction_coefficient=per)
    t = np.linalg.norm(g.tangential, axis=1)
    loaded = g.normal > 0
    assert np.allclose(g.utilisation[loaded], t[loaded] / (0.6 * g.normal[loaded]), rtol=1e-12)
    assert g2.utilisation[0] == pytest.approx(t[0] / (0.3 * g.normal[0]), rel=1e-12) or not loaded[0]
    assert np.allclose(g2.utilisation[1:], g.utilisation[1:])
    assert g.max_utilisation == g.utilisation.max()


def test_support_points_tiago_casters_detected_from_collision_spheres():
    """TIAGo's four fixed casters: collision spheres touching the floor (checked with Pinocchio's geometry model)."""
    robot = make_robot("tiago")
    supports = {c.name: c.point_in_platform for c in robot.support_points}
    path, dirs = mm_dyn.example_robot_data_urdf("tiago")
    m = pin.buildModelFromUrdf(str(path))
    geom = pin.buildGeomFromUrdf(m, str(path), pin.GeometryType.COLLISION, package_dirs=dirs)
    d, gd = m.createData(), geom.createData()
    pin.updateGeometryPlacements(m, d, geom, gd, pin.neutral(m))
    spheres = {}
    for i, go in enumerate(geom.geometryObjects):
        p = gd.oMg[i].translation
        if isinstance(go.geometry, pin.hppfcl.Sphere) and abs(p[2] - go.geometry.radius) < 1e-9:
            spheres[m.frames[go.parentFrame].name] = p
    assert set(spheres) == set(supports) and len(spheres) == 4
    for name, p in spheres.items():
        assert np.abs(supports[name][:2] - p[:2]).max() < 1e-12
    q = robot.neutral()
    g = robot.ground_forces(q, np.zeros(robot.nv), vdot=np.zeros(robot.nv))
    assert g.supported and len(g.polygon) == 6  # the wheels stick out sideways of the casters


def test_bad_input():
    robot = mm_dyn.load("planar_2dof")
    q, v = robot.neutral(), np.zeros(robot.nv)
    tau = np.zeros(robot.nu)
    with pytest.raises(InvalidArgumentError, match="on the floor"):
        robot.support_points = [(0.25, 0.0, 0.1)]
    with pytest.raises(InvalidArgumentError, match="fixed to the platform body"):
        robot.support_points = ["link1"]
    with pytest.raises(FrameNotFoundError):
        robot.support_points = ["no_such_frame"]
    for mu in (0.0, -0.5, float("nan"), "high"):
        with pytest.raises(InvalidArgumentError, match="friction coefficient"):
            robot.ground_forces(q, v, tau, friction_coefficient=mu)
        with pytest.raises(InvalidArgumentError):
            robot.friction_coefficient = mu
    with pytest.raises(InvalidArgumentError, match="contact names"):
        robot.ground_forces(q, v, tau, friction_coefficient={"nope": 0.5})
    with pytest.raises(InvalidArgumentError, match="exactly one"):
        robot.ground_forces(q, v, tau, vdot=v)
    with pytest.raises(InvalidArgumentError, match="exactly one"):
        robot.ground_forces(q, v)
    robot.support_points = []
    with pytest.raises(PlatformError, match=r"fewer than three.*support_points"):
        robot.ground_forces(q, v, tau)
    robot.support_points = [(0.0, 0.05)]  # on the axle's line
    with pytest.raises(PlatformError, match="one line"):
        robot.ground_forces(q, v, tau)
    robot.support_points = None  # the bundled default again
    assert len(robot.ground_forces(q, v, tau).names) == 4
    bad_q = q.copy()
    bad_q[0] = np.nan
    with pytest.raises(MmDynError, match="q"):
        robot.ground_forces(bad_q, v, tau)
    free = make_robot("free_base")
    with pytest.raises(PlatformError, match="no wheels"):
        free.ground_forces(free.neutral(), np.zeros(free.nv), np.zeros(free.nu))
