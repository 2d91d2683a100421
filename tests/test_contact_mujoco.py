"""Ground forces against MuJoCo: a contact simulator nobody here wrote (a test dependency, not a runtime one).

MuJoCo loads the bundled URDF; the test gives it a free base, a floor and a sphere of each
wheel's radius at each wheel (a point contact: a cylinder would touch at two points across its
width and scrub), with elliptic friction cones and the no-slip solver. The arm swings under a
PD law while the platform stands on three omni wheels, which MuJoCo's spheres hold in place
(each blocks sliding along its axle). At each state the ZMP and every wheel's normal load
(three contacts: determinate) from ``ground_forces``, fed MuJoCo's positions, velocities and
accelerations, agree with MuJoCo's contact forces within its soft-contact error; a faster swing
lifts a wheel in MuJoCo where mm-dyn's distribution has it pulling on the floor.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mm_dyn

mujoco = pytest.importorskip("mujoco", reason="the MuJoCo cross-check needs mujoco (pip install mujoco)")


def build(robot: mm_dyn.MobileManipulator):
    """MuJoCo model of ``robot``'s URDF with a free base, a floor and one sphere per wheel."""
    spec = mujoco.MjSpec.from_file(str(mm_dyn.urdf_directory() / f"{robot.name}.urdf"))
    spec.option.timestep = 5e-4
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.noslip_iterations = 20
    spec.option.impratio = 10.0
    spec.option.gravity = robot.model.gravity.linear
    for g in spec.geoms:
        g.contype = 0
        g.conaffinity = 0
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [5.0, 5.0, 0.1]
    floor.friction = [1.5, 0.005, 0.0001]
    root = spec.body("base_link")
    root.add_freejoint()
    spheres = {}
    for w in robot.wheels:
        body = spec.joint(w.joint).parent
        s = body.add_geom()
        s.type = mujoco.mjtGeom.mjGEOM_SPHERE
        s.size = [w.radius, 0.0, 0.0]
        s.friction = [1.5, 0.005, 0.0001]
        s.contype = s.conaffinity = 1
        s.condim = 3
        s.name = w.joint + "_sphere"
        spheres[w.joint] = s.name
    model = spec.compile()
    return model, {j: model.geom(n).id for j, n in spheres.items()}


def run(robot, amplitude: float, period: float, t_final: float, t_start: float = 0.2):
    """Swing the arm in MuJoCo; yield (t, q, v, vdot, normal loads by wheel, MuJoCo's ZMP) per recorded state."""
    model, sphere_of = build(robot)
    data = mujoco.MjData(model)
    floor_z = robot.contacts()[0].point_in_platform[2]
    data.qpos[:7] = [0.0, 0.0, -floor_z - 1e-4, 1.0, 0.0, 0.0, 0.0]
    arm = ["joint1", "joint2", "joint3"]
    jq = {j: model.joint(j).qposadr[0] for j in robot.coordinate_names[3:]}
    jv = {j: model.joint(j).dofadr[0] for j in robot.coordinate_names[3:]}
    q0 = {"joint1": 0.0, "joint2": 0.6, "joint3": -1.2}
    for j, val in q0.items():
        data.qpos[jq[j]] = val
    kp = {"joint1": 200.0, "joint2": 200.0, "joint3": 20.0}
    kd = {"joint1": 20.0, "joint2": 20.0, "joint3": 0.5}
    steps = round(t_final / model.opt.timestep)
    for k in range(steps):
        t = k * model.opt.timestep
        ramp = min(1.0, t / 0.3)
        for i, j in enumerate(arm):
            ref = q0[j] + ramp * amplitude * math.sin(2 * math.pi * t / period + i)
            data.qfrc_applied[jv[j]] = kp[j] * (ref - data.qpos[jq[j]]) - kd[j] * data.qvel[jv[j]]
        mujoco.mj_forward(model, data)
        if k % 20 == 0 and t > t_start:
            yield t, *state(robot, model, data, jq, jv, sphere_of)
        mujoco.mj_step(model, data)


def state(robot, model, data, jq, jv, sphere_of):
    w, x, y, z = data.qpos[3:7]
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    q = np.zeros(robot.n)
    q[:3] = data.qpos[0], data.qpos[1], yaw
    qdot = np.zeros(robot.n)
    qddot = np.zeros(robot.n)
    qdot[:3] = data.qvel[0], data.qvel[1], data.qvel[5]
    qddot[:3] = data.qacc[0], data.qacc[1], data.qacc[5]
    for i, name in enumerate(robot.coordinate_names[3:], start=3):
        q[i], qdot[i], qddot[i] = data.qpos[jq[name]], data.qvel[jv[name]], data.qacc[jv[name]]
    idx = robot.independent_indices
    normal = dict.fromkeys(sphere_of, 0.0)
    f6 = np.zeros(6)
    num, total = np.zeros(2), 0.0
    for c in range(data.ncon):
        con = data.contact[c]
        mujoco.mj_contactForce(model, data, c, f6)
        for joint, gid in sphere_of.items():
            if gid in (con.geom1, con.geom2):
                normal[joint] += f6[0]
                num += f6[0] * con.pos[:2]
                total += f6[0]
    zmp = num / total if total > 0 else np.full(2, np.nan)
    return q, qdot[idx], qddot[idx], normal, zmp


def test_normal_loads_and_zmp_agree_with_mujoco():
    robot = mm_dyn.load("omni_3dof", friction=False)
    weight = 9.81 * sum(i.mass for i in robot.model.inertias)
    worst_n = worst_zmp = 0.0
    zmps, loads = [], []
    for _, q, v, vdot, normal_mj, zmp_mj in run(robot, amplitude=0.5, period=1.0, t_final=1.0):
        g = robot.ground_forces(q, v, vdot=vdot)
        for j, n_mj in normal_mj.items():
            worst_n = max(worst_n, abs(g[j]["normal"] - n_mj) / weight)
        worst_zmp = max(worst_zmp, float(np.abs(g.zmp[:2] - zmp_mj).max()))
        zmps.append(g.zmp[:2])
        loads.append(g.normal)
    assert len(zmps) >= 50
    # the swing moves the ZMP by about 10 cm and each load by 30-50 % of the weight ...
    assert np.ptp(np.array(zmps), axis=0).max() > 0.05
    assert np.ptp(np.array(loads), axis=0).min() > 0.2 * weight
    # ... and MuJoCo's soft contacts agree: the loads within 1 % of the weight, the ZMP within 3 mm
    # (measured: 0.8 % and 2.2 mm at worst, 0.17 % and 0.4 mm median)
    assert worst_n < 0.01, worst_n
    assert worst_zmp < 3e-3, worst_zmp


def test_a_wheel_mujoco_lifts_is_one_mm_dyn_flags():
    """mm-dyn flags the wheel as MuJoCo's load on it reaches zero; MuJoCo's soft contact lets go a little later.

    Measured: mm-dyn's rigid distribution crosses zero at 0.16 s, where MuJoCo still has 7 N
    (2 % of the weight) on the wheel; MuJoCo lets go at 0.19 s, once the robot tilts on its
    compliant contacts.
    """
    robot = mm_dyn.load("omni_3dof", friction=False)
    weight = 9.81 * sum(i.mass for i in robot.model.inertias)
    lifted_mj = lifted_mm = None
    for t, q, v, vdot, normal_mj, _ in run(robot, amplitude=1.2, period=0.5, t_final=0.4, t_start=0.05):
        g = robot.ground_forces(q, v, vdot=vdot)
        if lifted_mm is None and g.lifted.any():
            names = {g.names[i] for i in np.flatnonzero(g.lifted)}
            lifted_mm = (t, names, max(normal_mj[j] for j in names))
        off = {j for j, n in normal_mj.items() if n < 1e-3 * weight}
        if off:
            lifted_mj = (t, off)
            break
    assert lifted_mj is not None, "the swing should lift a wheel in MuJoCo"
    assert lifted_mj[0] > 0.1  # after the start, on a standing robot
    assert lifted_mm is not None and lifted_mm[1] == lifted_mj[1]
    # mm-dyn flags it first, where MuJoCo's load on it is nearly gone, and MuJoCo lets go soon after
    assert lifted_mm[0] <= lifted_mj[0] <= lifted_mm[0] + 0.05, (lifted_mm, lifted_mj)
    assert lifted_mm[2] < 0.03 * weight, lifted_mm
