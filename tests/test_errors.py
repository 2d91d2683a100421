"""Bad input raises an exception derived from MmDynError that names the problem and the options."""

from __future__ import annotations

import numpy as np
import pytest

import mm_dyn

from .conftest import make_robot


def test_unknown_bundled_name_lists_the_bundled_robots():
    with pytest.raises(mm_dyn.UnknownRobotError) as info:
        mm_dyn.load("planar_3dof")
    msg = str(info.value)
    assert "planar_3dof" in msg and "planar_2dof" in msg and "omni_3dof" in msg
    assert isinstance(info.value, mm_dyn.MmDynError)


def test_missing_urdf_file(tmp_path):
    with pytest.raises(mm_dyn.URDFError, match="no such file"):
        mm_dyn.load(tmp_path / "absent.urdf", platform=mm_dyn.Omnidirectional(), end_effector="tool")


@pytest.mark.parametrize(
    "text",
    [
        "this is not xml",
        "<robot name='x'><link name='a'></robot>",  # unbalanced tags
        "<robot name='x'><joint name='j' type='revolute'><parent link='a'/><child link='b'/></joint></robot>",
    ],
)
def test_malformed_urdf(tmp_path, text):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(mm_dyn.URDFError) as info:
        mm_dyn.load(path, platform=mm_dyn.Omnidirectional(), end_effector="a")
    assert "bad.urdf" in str(info.value)


def test_urdf_path_needs_platform_and_end_effector():
    path = mm_dyn.urdf_directory() / "planar_2dof.urdf"
    with pytest.raises(mm_dyn.InvalidArgumentError, match="DifferentialDrive"):
        mm_dyn.load(path)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="end-effector"):
        mm_dyn.load(path, platform=mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint"))


def test_unknown_wheel_joint_lists_joints():
    path = mm_dyn.urdf_directory() / "planar_2dof.urdf"
    with pytest.raises(mm_dyn.JointNotFoundError) as info:
        mm_dyn.load(path, platform=mm_dyn.DifferentialDrive("left_wheel", "right_wheel_joint"), end_effector="tool")
    assert "left_wheel" in str(info.value) and "left_wheel_joint" in str(info.value)
    assert isinstance(info.value, mm_dyn.MmDynError)


def test_unknown_end_effector_frame():
    path = mm_dyn.urdf_directory() / "planar_2dof.urdf"
    with pytest.raises(mm_dyn.FrameNotFoundError) as info:
        mm_dyn.load(
            path, platform=mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint"), end_effector="gripper"
        )
    assert "gripper" in str(info.value) and "tool" in str(info.value)


def test_wheel_that_is_not_revolute():
    path, _ = mm_dyn.example_robot_data_urdf("tiago")
    with pytest.raises(mm_dyn.WheelError, match="revolute or continuous"):
        mm_dyn.load(
            path,
            platform=mm_dyn.DifferentialDrive("torso_lift_joint", "wheel_right_joint"),
            end_effector="arm_tool_link",
        )


def test_wheel_not_on_the_platform():
    path = mm_dyn.urdf_directory() / "planar_2dof.urdf"
    with pytest.raises(mm_dyn.WheelError, match="mounted on the platform"):
        mm_dyn.load(
            path, platform=mm_dyn.DifferentialDrive("joint2", "right_wheel_joint", radius=0.1), end_effector="tool"
        )


def test_wheel_radius_that_cannot_be_inferred(tmp_path):
    """Without a cylinder on the wheel link the radius must be given, and the error says how."""
    text = (mm_dyn.urdf_directory() / "planar_2dof.urdf").read_text()
    text = text.replace('<cylinder radius="0.1" length="0.04"/>', '<box size="0.2 0.04 0.2"/>')
    path = tmp_path / "boxy_wheels.urdf"
    path.write_text(text)
    with pytest.raises(mm_dyn.WheelError, match="radius=") as info:
        mm_dyn.load(
            path, platform=mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint"), end_effector="tool"
        )
    assert info.value.joint == "left_wheel_joint"
    robot = mm_dyn.load(
        path,
        platform=mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint", radius=0.1),
        end_effector="tool",
    )
    np.testing.assert_allclose(robot.F(robot.neutral()), make_robot("planar_2dof").F(robot.neutral()))


def test_wrong_platform_kind_is_explained():
    path = mm_dyn.urdf_directory() / "omni_3dof.urdf"
    # three omni wheels declared as a differential drive: too many constraints
    with pytest.raises(mm_dyn.PlatformError, match=r"degrees? of freedom"):
        mm_dyn.load(
            path,
            platform=mm_dyn.Omnidirectional([mm_dyn.Wheel(f"wheel{k}_joint", "conventional") for k in (1, 2, 3)]),
            end_effector="tool",
        )


def test_wheel_spec_validation():
    with pytest.raises(mm_dyn.InvalidArgumentError, match="conventional"):
        mm_dyn.Wheel("w", kind="mecanum")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="positive radius"):
        mm_dyn.Wheel("w", radius=-1.0)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="list"):
        mm_dyn.Omnidirectional("wheel1_joint")


@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((7, 1)), "abc"])
def test_wrong_shapes_print_the_shapes(bad):
    robot = make_robot("planar_2dof")
    with pytest.raises(mm_dyn.ShapeError) as info:
        robot.mass_matrix(bad)
    assert "(7,)" in str(info.value)
    v = np.zeros(robot.nv)
    with pytest.raises(mm_dyn.ShapeError, match=r"expected \(4,\)"):
        robot.forward_dynamics(robot.neutral(), v, np.zeros(2))
    with pytest.raises(mm_dyn.ShapeError, match="reduced velocity"):
        robot.forward_dynamics(robot.neutral(), np.zeros(7), np.zeros(4))


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")
@pytest.mark.parametrize("bad_value", [np.nan, np.inf, -np.inf])
def test_non_finite_input_is_named(bad_value):
    robot = make_robot("planar_2dof")
    q = robot.neutral()
    q[robot.index("joint2")] = bad_value
    with pytest.raises(mm_dyn.NonFiniteError, match="joint2"):
        robot.forward_dynamics(q, np.zeros(robot.nv), np.zeros(robot.nu))
    tau = np.zeros(robot.nu)
    tau[0] = bad_value
    with pytest.raises(mm_dyn.NonFiniteError, match="tau"):
        robot.forward_dynamics(robot.neutral(), np.zeros(robot.nv), tau)
    with pytest.raises(mm_dyn.NonFiniteError):
        robot.jacobian(q)


def test_slipping_velocity_is_rejected():
    robot = make_robot("planar_2dof")
    qdot = np.zeros(robot.n)
    qdot[1] = 1.0  # sideways at phi = 0
    with pytest.raises(mm_dyn.InvalidArgumentError, match="wheel constraints"):
        robot.reduced_velocity(robot.neutral(), qdot)


def test_composition_with_unknown_mount_frame():
    path, _ = mm_dyn.example_robot_data_urdf("ur5")
    with pytest.raises(mm_dyn.FrameNotFoundError, match="arm_mount"):
        mm_dyn.compose(
            "omni_platform",
            path,
            mm_dyn.Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"]),
            "tool0",
            mount_frame="top_plate",
        )


def test_fixed_joint_named_as_a_wheel():
    path = mm_dyn.urdf_directory() / "planar_2dof.urdf"
    with pytest.raises(mm_dyn.WheelError, match="fixed joint"):
        mm_dyn.load(
            path, platform=mm_dyn.DifferentialDrive("arm_mount_joint", "right_wheel_joint"), end_effector="tool"
        )


def test_directory_and_non_path_sources(tmp_path):
    with pytest.raises(mm_dyn.URDFError, match="directory"):
        mm_dyn.load(tmp_path, platform=mm_dyn.Omnidirectional(), end_effector="tool")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="bundled robot name"):
        mm_dyn.load(5)


def test_floating_joint_in_the_urdf_is_rejected(tmp_path):
    text = (mm_dyn.urdf_directory() / "planar_2dof.urdf").read_text()
    path = tmp_path / "floating.urdf"
    path.write_text(text.replace('<joint name="joint2" type="revolute">', '<joint name="joint2" type="floating">'))
    with pytest.raises(mm_dyn.URDFError, match="1-DOF joints"):
        mm_dyn.load(
            path, platform=mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint"), end_effector="tool"
        )


def test_bad_composition_placement():
    path, _ = mm_dyn.example_robot_data_urdf("ur5")
    omni = mm_dyn.Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"])
    for bad, match in ((2 * np.eye(4), "rigid transform"), (np.full((4, 4), np.nan), "finite"), ("abc", "4×4")):
        with pytest.raises(mm_dyn.InvalidArgumentError, match=match):
            mm_dyn.compose("omni_platform", path, omni, "tool0", mount_frame="arm_mount", placement=bad)


def test_scalar_arguments_are_checked():
    robot = make_robot("planar_2dof")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="radius"):
        mm_dyn.Wheel("w", radius="big")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="list"):
        mm_dyn.Omnidirectional(None)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="base_range"):
        robot.random_configuration(base_range=np.nan)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="tol"):
        robot.reduced_velocity(robot.neutral(), np.zeros(robot.n), tol=np.nan)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="rtol"):
        mm_dyn.simulate(robot, None, robot.neutral(), np.zeros(robot.nv), 0.01, method="DOP853", rtol=np.nan)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="complex"):
        robot.forward_dynamics(robot.neutral(), np.zeros(robot.nv), np.zeros(robot.nu) + 1j)
    with pytest.raises(mm_dyn.ShapeError, match="numeric"):
        robot.forward_dynamics(robot.neutral(), np.zeros(robot.nv), "a")
    r = robot.reduced_dynamics(robot.neutral(), np.zeros(robot.nv))
    with pytest.raises(mm_dyn.ShapeError):
        r.forward(np.zeros(3))
    with pytest.raises(mm_dyn.NonFiniteError):
        r.inverse(np.full(robot.nv, np.nan))


def test_simulation_ends_exactly_at_t_final():
    robot = make_robot("planar_2dof")
    v0 = np.full(robot.nv, 0.2)
    traj = mm_dyn.simulate(robot, None, robot.neutral(), v0, 0.25, 0.1)
    np.testing.assert_allclose(traj.t, [0.0, 0.1, 0.2, 0.25])
    ref = mm_dyn.simulate(robot, None, robot.neutral(), v0, 0.25, 0.001)
    np.testing.assert_allclose(traj.q[-1], ref.q[-1], atol=1e-6)
