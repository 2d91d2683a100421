"""Swedish/mecanum wheels, casters, locked and mimic joints on real robots, against independent references.

For every robot: forward dynamics against the Lagrange-multiplier (KKT) form
with constraint rows written from each wheel's contact geometry
(:mod:`tests.wheel_truth`), A F = 0, F'v against a finite difference, the energy
of a 10 s unforced frictionless simulation, and every contact slip-free along it.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import mm_dyn

from .wheel_truth import ContactGeometry, kkt_qddot

OMNI = ["wheel1_joint", "wheel2_joint", "wheel3_joint"]


@functools.cache
def build(name: str) -> mm_dyn.MobileManipulator:
    if name in ("mecanum_5dof", "caster_2dof"):
        return mm_dyn.load(name)
    if name == "tiago_pro":
        path, dirs = mm_dyn.example_robot_data_urdf("tiago_pro")
        platform = mm_dyn.Mecanum(
            "wheel_front_left_joint", "wheel_front_right_joint", "wheel_rear_left_joint", "wheel_rear_right_joint"
        )
        return mm_dyn.load(path, platform, "arm_left_tool_link", package_dirs=dirs)
    if name == "tiago_hand_locked":
        path, dirs = mm_dyn.example_robot_data_urdf("tiago")
        platform = mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint")
        return mm_dyn.load(path, platform, "arm_tool_link", package_dirs=dirs, locked_joints=["hand_*"])
    if name == "tiago_dual":
        return tiago_dual()
    if name in ("z1_omni", "panda_omni"):
        arm, ee = {"z1_omni": ("z1", "gripperStator"), "panda_omni": ("panda", "panda_hand")}[name]
        path, dirs = mm_dyn.example_robot_data_urdf(arm)
        return mm_dyn.compose(
            "omni_platform", path, mm_dyn.Omnidirectional(OMNI), ee, mount_frame="arm_mount", package_dirs=dirs
        )
    raise KeyError(name)


def tiago_dual() -> mm_dyn.MobileManipulator:
    """tiago_dual: suspension and hands locked, four passive casters (radii from the collision spheres)."""
    path, dirs = mm_dyn.example_robot_data_urdf("tiago_dual")
    casters = [
        mm_dyn.Caster(f"caster_{s}_1_joint", f"caster_{s}_2_joint")
        for s in ("back_left", "back_right", "front_left", "front_right")
    ]
    platform = mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint", casters=casters)
    return mm_dyn.load(
        path, platform, "arm_left_tool_link", package_dirs=dirs, locked_joints=["suspension_*", "hand_*"]
    )


ROBOTS = ("mecanum_5dof", "caster_2dof", "tiago_pro", "tiago_dual", "tiago_hand_locked", "z1_omni", "panda_omni")


@pytest.fixture(params=ROBOTS)
def robot(request):
    return build(request.param)


def test_forward_dynamics_equals_the_kkt_form_with_geometric_rows(robot):
    rng = np.random.default_rng(1)
    geometry = ContactGeometry(robot)
    worst = 0.0
    for _ in range(100):
        q = robot.random_configuration(rng)
        v = rng.normal(size=robot.nv)
        tau = rng.normal(size=robot.nu)
        vdot = robot.forward_dynamics(q, v, tau)
        qdd = robot.F(q) @ vdot + robot.F_dot(q, v) @ v
        ref = kkt_qddot(robot, geometry, q, v, tau)
        worst = max(worst, np.abs(qdd - ref).max() / max(1.0, np.abs(ref).max()))
    assert worst < 1e-9


def test_F_spans_the_geometric_null_space_and_Fdot_matches_finite_differences(robot):
    rng = np.random.default_rng(2)
    geometry = ContactGeometry(robot)
    for _ in range(5):
        q = robot.random_configuration(rng)
        v = rng.normal(size=robot.nv)
        F = robot.F(q)
        A_ref, _ = geometry.rows(q, F @ v)
        np.testing.assert_allclose(A_ref @ F, 0.0, atol=1e-12)
        np.testing.assert_allclose(robot.constraint_matrix(q) @ F, 0.0, atol=1e-12)
        assert np.linalg.matrix_rank(F) == robot.nv
        qdot = F @ v
        eps = 1e-6
        fd = (robot.F(q + eps * qdot) - robot.F(q - eps * qdot)) / (2 * eps)
        np.testing.assert_allclose(robot.F_dot(q, v) @ v, fd @ v, atol=1e-7 * max(1.0, np.abs(fd @ v).max()))


def test_exact_partials_of_A_and_F_match_finite_differences(robot):
    """∂A/∂q_i and ∂F/∂q_i (for the derivatives of the dynamics) against central differences, every i."""
    rng = np.random.default_rng(3)
    q = robot.random_configuration(rng)
    dA = robot.constraint_matrix_partials(q)
    dF = robot.F_partials(q)
    eps = 1e-6
    for i in range(robot.n):
        e = np.zeros(robot.n)
        e[i] = eps
        fdA = (robot.constraint_matrix(q + e) - robot.constraint_matrix(q - e)) / (2 * eps)
        fdF = (robot.F(q + e) - robot.F(q - e)) / (2 * eps)
        np.testing.assert_allclose(dA[i], fdA, atol=1e-8)
        np.testing.assert_allclose(dF[i], fdF, atol=1e-7 * max(1.0, np.abs(fdF).max()))


#: (duration [s], RK4 step [s]) of the energy run: 10 s for the bundled robots; 2 s for the
#: example-robot-data ones to keep the suite fast (their 10 s runs pass too, at ~10 s each).
ENERGY_RUN = {"mecanum_5dof": (10.0, 1e-3), "caster_2dof": (10.0, 2e-3)}


def test_energy_is_conserved_and_every_contact_rolls_without_slip(robot, request):
    """Unforced and frictionless (RK4): energy constant, A_ref(q) q' = 0 along the trajectory.

    The arms fall from random configurations and reach tens of rad/s, so the drift is
    measured against the largest kinetic energy of the run.
    """
    t_final, dt = ENERGY_RUN.get(request.node.callspec.params["robot"], (2.0, 1e-3))
    rng = np.random.default_rng(4)
    plant = robot.without_friction()
    q0 = plant.random_configuration(rng)
    v0 = 0.3 * rng.normal(size=plant.nv)
    traj = mm_dyn.simulate(plant, None, q0, v0, t_final, dt)
    energy = traj.energy()
    ke_max = max(plant.kinetic_energy(q, qd) for q, qd in zip(traj.q[::50], traj.qdot[::50], strict=True))
    assert np.abs(energy - energy[0]).max() / ke_max < 5e-5  # RK4 at 1 ms, joints at up to ~100 rad/s
    geometry = ContactGeometry(plant)
    slip = max(np.abs(geometry.rows(q, qd)[0] @ qd).max() for q, qd in zip(traj.q[::50], traj.qdot[::50], strict=True))
    assert slip < 1e-8


def test_mecanum_wheel_speeds_are_the_textbook_inverse_kinematics():
    """Lynch & Park, Modern Robotics Eq. 13.10: r w = v_x -+ v_y -+ (l + w) phi' per wheel (platform frame)."""
    robot = build("mecanum_5dof")
    r, lx, ly = 0.0475, 0.228, 0.158  # urdf/make_urdf.py
    rng = np.random.default_rng(5)
    signs = {"front_left": (-1, -1), "front_right": (1, 1), "rear_left": (1, -1), "rear_right": (-1, 1)}
    for _ in range(10):
        q = robot.random_configuration(rng, base_range=3.0)
        base_rates = rng.normal(size=3)
        c, s = math.cos(q[2]), math.sin(q[2])
        vx, vy = c * base_rates[0] + s * base_rates[1], -s * base_rates[0] + c * base_rates[1]
        v = np.zeros(robot.nv)
        v[:3] = base_rates
        qdot = robot.qdot(q, v)
        for wheel, (sy, sw) in signs.items():
            expected = (vx + sy * vy + sw * (lx + ly) * base_rates[2]) / r
            assert abs(qdot[robot.index(f"wheel_{wheel}_joint")] - expected) < 1e-12
        np.testing.assert_allclose(robot.wheel_speeds(q, base_rates), qdot[robot.wheel_indices], atol=1e-12)


def test_swedish_wheels_at_any_roller_angle_follow_the_roller_constraint():
    """30° rollers on the omni platform: u·(v_centre + phi' z × p) + r sin(γ) w = 0 for each wheel."""
    gamma = math.radians(30)
    wheels = [mm_dyn.Wheel(w, "swedish", roller_angle=gamma) for w in OMNI]
    robot = mm_dyn.load("omni_platform", mm_dyn.Omnidirectional(wheels))
    r, dist = 0.0245, 0.178  # urdf/make_urdf.py
    rng = np.random.default_rng(6)
    for _ in range(5):
        q = robot.random_configuration(rng)
        v = rng.normal(size=robot.nv)
        qdot = robot.qdot(q, v)
        c, s = math.cos(q[2]), math.sin(q[2])
        vb = np.array([c * qdot[0] + s * qdot[1], -s * qdot[0] + c * qdot[1]])
        for k, ang in enumerate(np.radians([90.0, 210.0, 330.0])):
            p = dist * np.array([math.cos(ang), math.sin(ang)])
            axle = p / dist  # radial axle
            t = np.array([-axle[1], axle[0]])
            u = math.cos(gamma) * axle + math.sin(gamma) * t
            v_centre = vb + qdot[2] * np.array([-p[1], p[0]])
            w = qdot[robot.index(OMNI[k])]
            assert abs(u @ v_centre + r * math.sin(gamma) * w) < 1e-12


def test_a_pure_sideways_wheel_command_moves_the_platform_sideways():
    """Wheel speeds of the textbook IK for v_y = 0.2 m/s, tracked by a wheel-speed loop: the base strafes."""
    robot = mm_dyn.load("mecanum_5dof", locked_joints=["arm_*"], friction=False)
    r, vy = 0.0475, 0.2
    w_ref = np.array([-vy, vy, vy, -vy]) / r  # front_left, front_right, rear_left, rear_right
    order = [
        robot.input_names.index(f"wheel_{k}_joint") for k in ("front_left", "front_right", "rear_left", "rear_right")
    ]
    wheel_idx = [robot.index(f"wheel_{k}_joint") for k in ("front_left", "front_right", "rear_left", "rear_right")]

    def controller(t, q, v):
        w = robot.qdot(q, v)[wheel_idx]
        tau = np.zeros(robot.nu)
        tau[order] = 10.0 * (w_ref - w)
        return tau

    traj = mm_dyn.simulate(robot, controller, robot.neutral(), np.zeros(robot.nv), 2.0, 1e-3)
    qdot, phi = traj.qdot[-1], traj.q[-1, 2]
    c, s = math.cos(phi), math.sin(phi)
    # platform-frame velocity (the start yaws the base by a few 1e-4 rad: its centre of mass is off-centre)
    vb = [c * qdot[0] + s * qdot[1], -s * qdot[0] + c * qdot[1], qdot[2]]
    np.testing.assert_allclose(vb, [0.0, vy, 0.0], atol=1e-9)
    assert abs(phi) < 1e-3
    assert abs(traj.q[-1, 0]) < 1e-3 * traj.q[-1, 1]
    assert traj.q[-1, 1] > 0.35


def test_swedish_and_mecanum_arguments_are_checked():
    with pytest.raises(mm_dyn.InvalidArgumentError, match="roller_angle"):
        mm_dyn.Wheel("w", "swedish")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="radians"):
        mm_dyn.Wheel("w", "swedish", roller_angle=45.0)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="leave the wheel speed free"):
        mm_dyn.Wheel("w", "swedish", roller_angle=0.0)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="front_left"):
        mm_dyn.Mecanum("a", "b", "c", "d", roller_angles={"left": 0.5})
    # the opposite handedness flips the sign of the strafing wheel pattern
    flipped = {k: -g for k, g in mm_dyn.platforms.MECANUM_ROLLER_ANGLES.items()}
    path = mm_dyn.urdf_directory() / "mecanum_5dof.urdf"
    names = [f"wheel_{k}_joint" for k in ("front_left", "front_right", "rear_left", "rear_right")]
    a = mm_dyn.load(path, mm_dyn.Mecanum(*names), "tool")
    b = mm_dyn.load(path, mm_dyn.Mecanum(*names, roller_angles=flipped), "tool")
    v = np.zeros(a.nv)
    v[1] = 1.0
    np.testing.assert_allclose(a.qdot(a.neutral(), v)[a.wheel_indices], -b.qdot(b.neutral(), v)[b.wheel_indices])


MECANUM_JOINTS = [f"wheel_{k}_joint" for k in ("front_left", "front_right", "rear_left", "rear_right")]


def test_skid_steer_is_a_platform_error_that_says_what_to_do():
    """Four fixed wheels on two axles cannot roll without slipping; two on different axles are no diff drive."""
    path = mm_dyn.urdf_directory() / "mecanum_5dof.urdf"
    skid = mm_dyn.Platform([mm_dyn.Wheel(j) for j in MECANUM_JOINTS], independent="wheels")
    with pytest.raises(mm_dyn.PlatformError, match="skid-steer") as err:
        mm_dyn.load(path, skid, "tool")
    assert "passive_joints" in str(err.value) and "one wheel per side" in str(err.value)
    with pytest.raises(mm_dyn.PlatformError, match="not on one axle"):
        mm_dyn.load(path, mm_dyn.DifferentialDrive("wheel_front_left_joint", "wheel_rear_right_joint"), "tool")
    # what the message proposes: one axle's wheels, the others passive
    robot = mm_dyn.load(
        path,
        mm_dyn.DifferentialDrive("wheel_front_left_joint", "wheel_front_right_joint"),
        "tool",
        passive_joints=["wheel_rear_*"],
    )
    assert robot.nv == robot.n - 3
    assert not {"wheel_rear_left_joint", "wheel_rear_right_joint"} & set(robot.input_names)
