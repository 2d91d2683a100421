"""Wheels on the floor that the platform does not name are reported, not loaded silently as arm joints."""

from __future__ import annotations

import warnings

import pytest

import mm_dyn
from mm_dyn.description import read_description
from mm_dyn.undeclared_wheels import UndeclaredWheelWarning, undeclared_wheels

from .test_description_upstream import HUSKY, HUSKY_DD, UPSTREAM, _property, _stand_ins


@pytest.fixture(scope="module")
def husky(tmp_path_factory):
    return read_description(HUSKY, package_dirs=[UPSTREAM, _stand_ins(tmp_path_factory.mktemp("deps"))])


def test_husky_rear_wheels_left_out_of_the_platform_are_named(husky):
    with pytest.warns(UndeclaredWheelWarning) as record:
        robot = mm_dyn.load(husky, HUSKY_DD, "top_plate_link")
    message = str(record[0].message)
    assert "'rear_left_wheel'" in message and "'rear_right_wheel'" in message and "passive_joints" in message
    radius = _property(HUSKY, "wheel_radius")  # the upstream xacro's own number
    assert undeclared_wheels(robot) == [("rear_left_wheel", pytest.approx(radius)), ("rear_right_wheel", radius)]
    assert "rear_left_wheel" in robot.input_names  # what the warning is about: an actuated "arm" joint


def test_husky_with_its_rear_wheels_passive_loads_without_a_warning(husky):
    with warnings.catch_warnings():
        warnings.simplefilter("error", UndeclaredWheelWarning)
        robot = mm_dyn.load(husky, HUSKY_DD, "top_plate_link", passive_joints=["rear_*_wheel"])
    assert undeclared_wheels(robot) == []


@pytest.mark.parametrize("name", ["planar_2dof", "mecanum_5dof", "omni_3dof", "car_2dof", "pr2_base_2dof"])
def test_bundled_robots_have_no_undeclared_wheel(name):
    assert undeclared_wheels(mm_dyn.load(name)) == []


def test_a_urdf_without_a_platform_names_its_wheel_like_joints():
    """The error lists the wheels (and casters) of the URDF, and the platform it suggests loads."""
    import re

    for name, wheels, casters in (
        ("tiago", ["wheel_left_joint", "wheel_right_joint"], 0),
        ("tiago_pro", [f"wheel_{s}_joint" for s in ("front_left", "front_right", "rear_left", "rear_right")], 0),
        ("tiago_dual", ["wheel_left_joint", "wheel_right_joint"], 4),
    ):
        path, dirs = mm_dyn.example_robot_data_urdf(name)
        with pytest.raises(mm_dyn.InvalidArgumentError) as err:
            mm_dyn.load(path, package_dirs=dirs)
        text = str(err.value)
        assert re.findall(r"'(\w+)' \(r = ", text) == wheels, text
        assert text.count("a caster (swivel") == casters
        if name == "tiago":  # (legged robots' hips, below, are not listed: their feet are lower)
            left, right = re.search(r"platform=mm_dyn\.DifferentialDrive\('(\w+)', '(\w+)'\)", text).groups()
            robot = mm_dyn.load(path, mm_dyn.DifferentialDrive(left, right), "arm_tool_link", package_dirs=dirs)
            assert robot.platform.wheel_names == tuple(wheels)
    for name in ("go1", "anymal"):
        path, dirs = mm_dyn.example_robot_data_urdf(name)
        with pytest.raises(mm_dyn.InvalidArgumentError) as err:
            mm_dyn.load(path, package_dirs=dirs)
        assert "look like wheels" not in str(err.value)
