"""Bad ROS descriptions: each an mm-dyn error naming the package or file and the directories searched."""

from __future__ import annotations

from pathlib import Path

import pytest

import mm_dyn
from mm_dyn.description import read_description

DATA = Path(__file__).parent / "data" / "ros"
XACRO = DATA / "mini_base_description" / "urdf" / "robot.urdf.xacro"
DD = mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint")
HEAD = '<?xml version="1.0"?>\n<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="bad">\n'
LINK = '<link name="base_link"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'
LINK += "</inertial></link>\n"


def _xacro(tmp_path: Path, body: str, name: str = "bad.urdf.xacro") -> Path:
    path = tmp_path / name
    path.write_text(HEAD + body + "</robot>\n")
    return path


def test_unresolvable_find_names_the_package_and_the_directories(tmp_path):
    path = _xacro(tmp_path, '<xacro:include filename="$(find no_such_description)/urdf/x.xacro"/>\n' + LINK)
    other = tmp_path / "elsewhere"
    other.mkdir()
    with pytest.raises(mm_dyn.PackageNotFoundError) as info:
        read_description(path, package_dirs=[other])
    msg = str(info.value)
    assert info.value.package == "no_such_description" and "$(find no_such_description)" in msg
    assert str(other) in info.value.searched and str(other) in msg and "package_dirs" in msg
    assert "bad.urdf.xacro" in msg


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        (
            LINK + '<link name="x"><visual><geometry><box size="${undefined_width} 1 1"/></geometry></visual></link>',
            "undefined_width",
        ),
        (LINK + '<xacro:no_such_macro name="x"/>', "no_such_macro"),
        (LINK + '<link name="$(arg not_declared)"/>', "not_declared"),
        (LINK + '<xacro:property name="w" value="0.1"/><link name="x"', "not well-formed"),
    ],
    ids=["undefined-property", "undefined-macro", "undeclared-arg", "malformed-xml"],
)
def test_xacro_errors_name_the_file_and_the_problem(tmp_path, body, expected):
    path = _xacro(tmp_path, body)
    with pytest.raises(mm_dyn.XacroError) as info:
        mm_dyn.load(path, DD, "tool")
    msg = str(info.value)
    assert expected in msg and str(path) in msg and msg.startswith("cannot load robot description")
    assert isinstance(info.value, mm_dyn.URDFError)


def test_an_error_inside_an_included_macro_names_the_macro_and_the_include(tmp_path):
    (tmp_path / "part.xacro").write_text(
        HEAD + '<xacro:macro name="part" params="size"><link name="p"><visual><geometry>'
        '<box size="${size * scale_missing} 1 1"/></geometry></visual></link></xacro:macro></robot>\n'
    )
    path = _xacro(tmp_path, '<xacro:include filename="part.xacro"/>' + LINK + '<xacro:part size="2"/>')
    with pytest.raises(mm_dyn.XacroError, match="scale_missing") as info:
        read_description(path)
    assert "'part'" in str(info.value) and "bad.urdf.xacro" in str(info.value)


def test_bad_xacro_arguments():
    with pytest.raises(mm_dyn.InvalidArgumentError, match="arm_lenght") as info:
        mm_dyn.load(XACRO, DD, "tool", xacro_args={"arm_lenght": 0.5})
    assert "arm_length" in str(info.value) and "wheel_mesh" in str(info.value)  # the valid names
    with pytest.raises(mm_dyn.InvalidArgumentError, match="not a xacro file"):
        mm_dyn.load(mm_dyn.urdf_directory() / "planar_2dof.urdf", DD, "tool", xacro_args={"prefix": "a_"})
    with pytest.raises(mm_dyn.InvalidArgumentError, match="xacro_args"):
        mm_dyn.load(XACRO, DD, "tool", xacro_args=["prefix:=a_"])
    from mm_dyn.cli import main

    assert main(["info", str(XACRO), "--left-wheel", "left_wheel_joint", "--xacro-arg", "prefix=a_"]) == 2


def test_missing_wheel_meshes_name_the_file_and_the_directories(tmp_path):
    """An unknown package:// package, and a file missing from a package that exists."""
    pkg = tmp_path / "wheel_meshes"
    pkg.mkdir()
    (pkg / "package.xml").write_text("<package><name>wheel_meshes</name></package>")
    for uri, named in [
        ("package://no_such_meshes/meshes/wheel.stl", "no_such_meshes"),
        ("package://wheel_meshes/meshes/missing.stl", str(pkg.resolve())),
    ]:
        with pytest.raises(mm_dyn.PackageNotFoundError) as info:
            mm_dyn.load(XACRO, DD, "tool", package_dirs=[tmp_path], xacro_args={"wheel_mesh": uri})
        msg = str(info.value)
        assert uri in msg and named in msg and str(tmp_path) in msg and "left_wheel_joint" in msg
    # given the radius, the robot loads; its visual model then names the mesh it cannot find
    robot = mm_dyn.load(
        XACRO,
        mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint", radius=0.08),
        "tool",
        package_dirs=[tmp_path],
        xacro_args={"wheel_mesh": "package://wheel_meshes/meshes/missing.stl"},
    )
    with pytest.raises(mm_dyn.PackageNotFoundError, match=r"visual mesh .*missing\.stl.*left_wheel_link"):
        robot.visual_model  # noqa: B018
