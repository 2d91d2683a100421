"""Write the malformed-URDF corpus of tests/test_malformed_urdfs.py (run it after editing a case).

Each case is a small differential-drive robot (``VALID`` below: wheels ``wheel_left`` and
``wheel_right``, an arm of two joints, the end effector ``tool``) broken in one way.
``EXPECTED.json`` maps each file to the fragment its URDFError message must hold (the
element at fault), to ``null`` where the file must load, or to ``"warns: <fragment>"`` where
it must load with a URDFWarning holding the fragment; the test reads both.
"""

from __future__ import annotations

import json
from pathlib import Path

HERE = Path(__file__).parent

INERTIA = '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>'
VALID = f"""<robot name="corpus">
  <link name="base_link"><inertial><mass value="10"/>{INERTIA}</inertial></link>
  <link name="wheel_left_link"><inertial><mass value="1"/>{INERTIA}</inertial>
    <collision><geometry><cylinder radius="0.1" length="0.04"/></geometry></collision></link>
  <link name="wheel_right_link"><inertial><mass value="1"/>{INERTIA}</inertial>
    <collision><geometry><cylinder radius="0.1" length="0.04"/></geometry></collision></link>
  <link name="link1"><inertial><origin xyz="0 0 0.2" rpy="0 0 0"/><mass value="2"/>{INERTIA}</inertial></link>
  <link name="link2"><inertial><origin xyz="0.15 0 0" rpy="0 0 0"/><mass value="1"/>{INERTIA}</inertial></link>
  <link name="tool"/>
  <joint name="wheel_left" type="continuous"><parent link="base_link"/><child link="wheel_left_link"/>
    <origin xyz="0 0.2 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="wheel_right" type="continuous"><parent link="base_link"/><child link="wheel_right_link"/>
    <origin xyz="0 -0.2 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="joint1" type="revolute"><parent link="base_link"/><child link="link1"/>
    <origin xyz="0.2 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/><dynamics damping="0.1" friction="0"/></joint>
  <joint name="joint2" type="prismatic"><parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="10" velocity="1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="link2"/><child link="tool"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/></joint>
</robot>
"""


def sub(old: str, new: str, count: int = 1) -> str:
    assert VALID.count(old) >= count, old
    return VALID.replace(old, new, count)


J2_AXIS = '<axis xyz="1 0 0"/>'
MIMIC = '<limit lower="0" upper="0.5" effort="10" velocity="1"/>'
LAUGHS = "".join(f'<!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">' for i in range(1, 10))
CASES: dict[str, tuple[str, str | None]] = {
    # (text, fragment of the error, or None: loads)
    "valid.urdf": (VALID, None),
    "truncated.urdf": (VALID[: len(VALID) // 2], "not well-formed XML"),
    "truncated_in_tag.urdf": (VALID[: VALID.index('<joint name="joint2"') + 9], "not well-formed XML"),
    "empty.urdf": ("", "no <robot> element"),
    "binary_garbage.urdf": ("\x00\x01<robot\x02\xff", "not well-formed XML"),
    "not_a_robot.urdf": (VALID.replace("<robot", "<rob0t").replace("</robot>", "</rob0t>"), "no <robot> element"),
    "wrong_root.urdf": ("<sdf><robot name='x'/></sdf>", "root element is <sdf>"),
    "no_links.urdf": ('<robot name="x"></robot>', "has no <link>"),
    "unknown_tags.urdf": (
        sub('<link name="tool"/>', '<link name="tool"><gazebo_thing a="1"/></link><frobnicate/>'),
        None,
    ),
    "missing_inertial_on_a_moving_leaf.urdf": (
        sub(
            f'<mass value="1"/>{INERTIA}</inertial></link>\n  <link name="tool"/>', '</link>\n  <link name="tool"/>'
        ).replace('<link name="link2"><inertial><origin xyz="0.15 0 0" rpy="0 0 0"/></link>', '<link name="link2"/>'),
        "warns: <joint name='joint2'> moves no mass",  # loads; its dynamics raise SingularConfigurationError
    ),
    "missing_mass.urdf": (sub('<mass value="2"/>', ""), "<link name='link1'> <inertial> has no <mass>"),
    "nan_origin.urdf": (sub('xyz="0.2 0 0.3"', 'xyz="0.2 nan 0.3"'), "<joint name='joint1'> <origin xyz>"),
    "inf_rpy.urdf": (
        sub('<origin xyz="0 0 0.4" rpy="0 0 0"/>', '<origin xyz="0 0 0.4" rpy="0 inf 0"/>'),
        "<joint name='joint2'> <origin rpy>",
    ),
    "huge_origin.urdf": (sub('xyz="0.3 0 0"', 'xyz="1e300 0 0"'), "<joint name='tool_joint'> <origin xyz>"),
    "short_origin.urdf": (sub('xyz="0.2 0 0.3"', 'xyz="0.2 0"'), "must hold 3 number(s)"),
    "text_in_origin.urdf": (sub('xyz="0.2 0 0.3"', 'xyz="0.2 zero 0.3"'), "must hold numbers"),
    "nan_mass.urdf": (sub('<mass value="2"/>', '<mass value="nan"/>'), "<link name='link1'> <mass> value"),
    "inf_mass.urdf": (sub('<mass value="1"/>', '<mass value="inf"/>'), "<link name='wheel_left_link'> <mass> value"),
    "negative_mass.urdf": (
        sub('<mass value="10"/>', '<mass value="-10"/>'),
        "<link name='base_link'> <mass> value = -10.0 is negative",
    ),
    "huge_mass.urdf": (sub('<mass value="10"/>', '<mass value="1e12"/>'), "<link name='base_link'> <mass> value"),
    "nan_inertia.urdf": (
        VALID.replace(INERTIA, INERTIA.replace('izz="0.01"', 'izz="nan"'), 1),
        "<link name='base_link'> <inertia> izz",
    ),
    "negative_inertia.urdf": (
        VALID.replace(INERTIA, INERTIA.replace('ixx="0.01"', 'ixx="-0.5"'), 1),
        "not positive semi-definite",
    ),
    "huge_inertia.urdf": (
        VALID.replace(INERTIA, INERTIA.replace('iyy="0.01"', 'iyy="1e308"'), 1),
        "<link name='base_link'> <inertia> iyy",
    ),
    "triangle_violated.urdf": (
        VALID.replace(INERTIA, INERTIA.replace('izz="0.01"', 'izz="0.05"'), 1),
        "warns: <link name='base_link'> <inertia> violates the triangle inequality",
    ),
    "missing_inertia.urdf": (VALID.replace(INERTIA, "", 1), "<link name='base_link'> <inertial> has no <inertia>"),
    "nan_limit.urdf": (sub('lower="-2"', 'lower="nan"'), "<joint name='joint1'> <limit> lower"),
    "inf_limit.urdf": (sub('upper="0.5"', 'upper="inf"'), "<joint name='joint2'> <limit> upper"),
    "huge_limit.urdf": (sub('lower="-2" upper="2"', 'lower="-1e16" upper="1e16"'), None),
    "inverted_limit.urdf": (
        sub('lower="-2" upper="2"', 'lower="2" upper="-2"'),
        "<joint name='joint1'> <limit> lower = 2.0 > upper",
    ),
    "negative_effort.urdf": (
        sub('effort="10" velocity="2"', 'effort="-10" velocity="2"'),
        "<joint name='joint1'> <limit> effort",
    ),
    "revolute_without_limit.urdf": (
        sub('<limit lower="-2" upper="2" effort="10" velocity="2"/>', ""),
        "<joint name='joint1'> is revolute but has no <limit",
    ),
    "nan_damping.urdf": (sub('damping="0.1"', 'damping="nan"'), "<joint name='joint1'> <dynamics> damping"),
    "negative_damping.urdf": (
        sub('damping="0.1"', 'damping="-3"'),
        "<joint name='joint1'> <dynamics> damping = -3.0 is negative",
    ),
    "huge_damping.urdf": (sub('damping="0.1"', 'damping="1e200"'), "<joint name='joint1'> <dynamics> damping"),
    "zero_axis.urdf": (
        sub(J2_AXIS, '<axis xyz="0 0 0"/>'),
        "<joint name='joint2'> <axis xyz='0 0 0'> is the zero vector",
    ),
    "nan_axis.urdf": (sub(J2_AXIS, '<axis xyz="nan 0 1"/>'), "<joint name='joint2'> <axis xyz>"),
    "non_unit_axis.urdf": (sub(J2_AXIS, '<axis xyz="3 0 0"/>'), None),
    "floating_joint.urdf": (
        sub('name="joint1" type="revolute"', 'name="joint1" type="floating"'),
        "<joint name='joint1'> is of type 'floating'",
    ),
    "planar_joint.urdf": (
        sub('name="joint2" type="prismatic"', 'name="joint2" type="planar"'),
        "<joint name='joint2'> is of type 'planar'",
    ),
    "unknown_joint_type.urdf": (
        sub('name="joint1" type="revolute"', 'name="joint1" type="ball"'),
        "<joint name='joint1'> has type 'ball'",
    ),
    "missing_joint_type.urdf": (
        sub('name="joint1" type="revolute"', 'name="joint1"'),
        "<joint name='joint1'> has type None",
    ),
    "missing_child_link.urdf": (
        sub('<child link="link2"/>', '<child link="link_two"/>'),
        "<joint name='joint2'> names the child link 'link_two'",
    ),
    "missing_parent_link.urdf": (
        sub('<parent link="link1"/>', '<parent link="nowhere"/>'),
        "<joint name='joint2'> names the parent link 'nowhere'",
    ),
    "no_child.urdf": (sub('<child link="link2"/>', ""), "<joint name='joint2'> needs exactly one <child"),
    "duplicate_link.urdf": (
        sub('<link name="tool"/>', '<link name="tool"/><link name="tool"/>'),
        "two <link> elements are named 'tool'",
    ),
    "duplicate_joint.urdf": (sub('name="tool_joint"', 'name="joint1"'), "two <joint> elements are named 'joint1'"),
    "unnamed_link.urdf": (sub('<link name="tool"/>', '<link name="tool"/><link/>'), "a <link> has no name"),
    "two_roots.urdf": (
        sub('<link name="tool"/>', '<link name="tool"/><link name="stray"/>'),
        "'base_link', 'stray' are all roots",
    ),
    # Pinocchio 4.1's buildModelFromXML crashes the process (SIGSEGV) on this file: it must be refused first
    "joint_loop.urdf": (
        sub(
            "</robot>", '<joint name="closing" type="fixed"><parent link="link2"/><child link="link1"/></joint></robot>'
        ),
        "<link name='link1'> is the child of two joints",
    ),
    "cycle_without_root.urdf": (
        '<robot name="loop"><link name="a"/><link name="b"/>'
        '<joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>'
        '<joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>',
        "no root",
    ),
    "self_joint.urdf": (sub('<child link="link2"/>', '<child link="link1"/>'), "as both parent and child"),
    "mimic_self.urdf": (
        sub(MIMIC, MIMIC + '<mimic joint="joint2" multiplier="1"/>'),
        "<joint name='joint2'> <mimic joint='joint2'> mimics itself",
    ),
    "mimic_missing.urdf": (
        sub(MIMIC, MIMIC + '<mimic joint="joint9"/>'),
        "<joint name='joint2'> <mimic> names the joint 'joint9'",
    ),
    "mimic_cycle.urdf": (
        sub(MIMIC, MIMIC + '<mimic joint="joint1"/>').replace(
            '<limit lower="-2" upper="2" effort="10" velocity="2"/>',
            '<limit lower="-2" upper="2" effort="10" velocity="2"/><mimic joint="joint2"/>',
        ),
        "the <mimic> joints form a cycle",
    ),
    "mimic_nan_multiplier.urdf": (
        sub(MIMIC, MIMIC + '<mimic joint="joint1" multiplier="nan"/>'),
        "<joint name='joint2'> <mimic> multiplier",
    ),
    "negative_cylinder.urdf": (
        sub('<cylinder radius="0.1"', '<cylinder radius="-0.1"'),
        "<link name='wheel_left_link'> <collision> <cylinder> radius",
    ),
    "zero_cylinder.urdf": (sub('<cylinder radius="0.1"', '<cylinder radius="0"'), "<cylinder> radius is 0"),
    "billion_laughs.urdf": (
        f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY lol0 "lol">{LAUGHS}]>\n'
        + VALID.replace('name="corpus"', 'name="&lol9;"'),
        "declares an XML entity",
    ),
    "external_entity.urdf": (
        '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY secret SYSTEM "file:///etc/passwd">]>\n'
        + VALID.replace('name="corpus"', 'name="&secret;"'),
        "declares an XML entity",
    ),
    "external_dtd.urdf": (
        '<?xml version="1.0"?>\n<!DOCTYPE robot SYSTEM "file:///etc/passwd">\n' + VALID,
        "names an external DTD",
    ),
    "parameter_entity.urdf": (
        '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY % p SYSTEM "file:///etc/passwd"> %p;]>\n' + VALID,
        "declares an XML entity",
    ),
}


def main() -> None:
    expected = {}
    for name, (text, fragment) in CASES.items():
        (HERE / name).write_text(text)
        expected[name] = fragment
    (HERE / "EXPECTED.json").write_text(json.dumps(expected, indent=1, ensure_ascii=False) + "\n")


if __name__ == "__main__":
    main()
