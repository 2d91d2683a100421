"""Loading, coordinates and composition against Pinocchio's own view of the same URDFs."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import mm_dyn

from .conftest import make_robot


def test_coordinates_follow_pinocchio_velocity_order(robot):
    m = robot.model
    names = [m.names[j] for j in range(1, m.njoints)]
    assert list(robot.coordinate_names) == names
    assert robot.coordinate_names[:3] == ("platform_x", "platform_y", "platform_yaw")
    assert robot.n == m.nv
    assert set(robot.input_names) <= set(robot.coordinate_names)
    assert len(robot.input_names) == robot.nu


def test_to_pinocchio_round_trip_and_continuous_joints(robot, rng):
    q = robot.random_configuration(rng)
    qp = robot.to_pinocchio(q)
    assert qp.shape == (robot.model.nq,)
    np.testing.assert_allclose(robot.from_pinocchio(qp), q, atol=1e-12)
    for w in robot.wheels:
        j = robot.model.joints[w.joint_id]
        if j.nq == 2:  # continuous joint: (cos, sin) in Pinocchio
            np.testing.assert_allclose(qp[j.idx_q : j.idx_q + 2], [np.cos(q[w.index]), np.sin(q[w.index])])
    # the same configuration seen by Pinocchio directly: a joint's placement
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, qp)
    np.testing.assert_allclose(data.oMi[3].translation[:2], q[:2], atol=1e-12)


def test_tiago_loads_from_wheel_names_and_end_effector_alone():
    path, _ = mm_dyn.example_robot_data_urdf("tiago")
    tiago = mm_dyn.load(
        path, platform=mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint"), end_effector="arm_tool_link"
    )
    assert tiago.nv == tiago.n - 3
    radii = {w.joint: w.radius for w in tiago.wheels}
    assert radii == {"wheel_left_joint": 0.0985, "wheel_right_joint": 0.0985}  # the collision cylinders
    assert abs(abs(tiago.wheels[0].center_in_platform[1]) - 0.2022) < 1e-9  # wheel joint origins


def test_composed_arm_sits_where_it_was_mounted(rng):
    """End effector of UR5-on-platform = platform pose · mount · UR5's own forward kinematics."""
    path, dirs = mm_dyn.example_robot_data_urdf("ur5")
    placement = pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, 0.3), np.array([0.05, -0.02, 0.01]))
    robot = mm_dyn.compose(
        "omni_platform",
        path,
        mm_dyn.Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"]),
        "tool0",
        mount_frame="arm_mount",
        placement=placement.homogeneous,
        package_dirs=dirs,
    )
    ur5 = pin.buildModelFromUrdf(str(path))
    ur5_data = ur5.createData()
    q = robot.random_configuration(rng)
    q_arm = np.array([q[robot.index(ur5.names[j])] for j in range(1, ur5.njoints)])
    pin.framesForwardKinematics(ur5, ur5_data, q_arm)
    arm_T_tool = ur5_data.oMf[ur5.getFrameId("tool0")]
    world_T_platform = pin.SE3(robot.transform_platform_to_world(q))
    platform_T_mount = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.0245 + 0.2]))  # omni_platform's arm_mount
    expected = world_T_platform * platform_T_mount * placement * arm_T_tool
    np.testing.assert_allclose(robot.transform_end_effector_to_world(q), expected.homogeneous, atol=1e-12)
    # UR5's base_link clashes with the platform's and was prefixed; its joints kept their names
    assert robot.model.existFrame("arm_base_link") and "shoulder_pan_joint" in robot.coordinate_names
    visual_names = [g.name for g in robot.visual_model.geometryObjects]
    assert len(visual_names) == len(set(visual_names)) and "arm_base_link_0" in visual_names
    total = sum(i.mass for i in robot.model.inertias)
    ur5_mass = sum(i.mass for i in ur5.inertias)
    platform_mass = sum(i.mass for i in make_robot("omni_platform").model.inertias)
    np.testing.assert_allclose(total, ur5_mass + platform_mass)


def test_bundled_robot_summary_mentions_wheels_and_masses():
    text = make_robot("omni_3dof").summary()
    assert "radius 0.0245 m" in text and "total 37.75" in text


def test_added_frame_is_usable_everywhere(rng):
    robot = mm_dyn.load("planar_2dof")
    copy_ = robot.without_friction()
    for k in range(20):
        robot.add_frame(f"probe{k}", parent="platform", translation=(0.1 * k, 0.2, 0.0))
    q = robot.random_configuration(rng)
    T = robot.transform_platform_to_world(q)
    expected = T[:3, :3] @ np.array([0.5, 0.2, 0.0]) + T[:3, 3]
    np.testing.assert_allclose(robot.end_effector_position(q, frame="probe5"), expected, atol=1e-12)
    for _ in range(200):
        robot.constraint_matrix(q)  # constraint rows use joint data only
    assert not copy_.model.existFrame("probe0")  # the copy has its own model
    np.testing.assert_allclose(copy_.F(q), robot.F(q))
    with pytest.raises(mm_dyn.InvalidArgumentError, match="does not have yet"):
        robot.add_frame("probe1")
