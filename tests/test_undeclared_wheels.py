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
