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
    with pytest.raises(mm_dyn.PlatformError, match="degrees of freedom"):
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
