"""Steered wheels: classes (2,1), (1,1) and (1,2) against a KKT solve, no slip, derivatives, bad input."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import mm_dyn
from mm_dyn.testing import random_robot

from .derivative_checks import central, rel
from .steered_truth import SteeredGeometry, kkt_qddot

SW = mm_dyn.SteeredWheel
CAR = mm_dyn.urdf_directory() / "car_2dof.urdf"
CASTER = mm_dyn.urdf_directory() / "caster_2dof.urdf"
CASTERS = [
    mm_dyn.Caster(swivel="caster_front_swivel_joint", wheel="caster_front_wheel_joint"),
    mm_dyn.Caster(swivel="caster_rear_swivel_joint", wheel="caster_rear_wheel_joint"),
]

#: a steered drive wheel under the centre of caster_2dof (its drive wheels are locked): class (2,1)
STEERED_SNIPPET = """  <link name="steer_link"><inertial><origin xyz="0 0 0"/><mass value="0.4"/>
    <inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <joint name="steer_joint" type="continuous"><parent link="base_link"/><child link="steer_link"/>
    <origin xyz="0.1 0.05 0.1" rpy="0 0 0"/><axis xyz="AXIS"/><limit effort="50" velocity="5"/></joint>
  <link name="drive_link"><inertial><origin xyz="0 0 0"/><mass value="1.0"/>
    <inertia ixx="3e-3" ixy="0" ixz="0" iyy="5e-3" iyz="0" izz="3e-3"/></inertial>
    <visual><geometry><cylinder radius="0.1" length="0.04"/></geometry></visual></link>
  <joint name="drive_joint" type="continuous"><parent link="steer_link"/><child link="drive_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit effort="50" velocity="50"/></joint>
</robot>
"""


def _one_steered_wheel(tmp_path, axis: str = "0 0 1"):
    path = tmp_path / f"one_steered_{axis.replace(' ', '_')}.urdf"
    path.write_text(CASTER.read_text().replace("</robot>\n", STEERED_SNIPPET.replace("AXIS", axis)))
    return path


def class_21(tmp_path):
    return mm_dyn.load(
        _one_steered_wheel(tmp_path),
        mm_dyn.SteeredPlatform([SW(steer="steer_joint", wheel="drive_joint")], casters=CASTERS),
        "tool",
        locked_joints=["left_wheel_joint", "right_wheel_joint"],
    )


def tricycle():
    return mm_dyn.load(
        CAR,
        mm_dyn.SteeredPlatform(
            [SW(steer="front_left_steer_joint", wheel="front_left_wheel_joint")],
            wheels=["rear_left_wheel_joint", "rear_right_wheel_joint"],
        ),
        "tool",
        locked_joints=["front_right_steer_joint", "front_right_wheel_joint"],
    )


def _differences(robot, q, v, tau, variant):
    """(∂v'/∂q, ∂v'/∂v, ∂v'/∂τ) by central differences of forward_dynamics.

    v' is quadratic in v and linear in τ (K v' = S τ + C(q, v)), so central differences are exact
    there at any step: large steps (1e-2, 1e-1) keep the rounding of a poorly conditioned K (the
    PR2-type base reaches cond K ~ 1e6) out of the reference; q takes 1e-6.
    """
    fd = robot.forward_dynamics
    return (
        central(lambda x: fd(x, v, tau, model=variant), q, 1e-6),
        central(lambda x: fd(q, x, tau, model=variant), v, 1e-2),
        central(lambda x: fd(q, v, x, model=variant), tau, 1e-1),
    )


def _states(robot, rng, count):
    for _ in range(count):
        q = robot.random_configuration(rng)  # the coordinated steering angles follow the ICR
        yield q, rng.normal(size=robot.nv), rng.normal(size=robot.nu)


def _check_against_kkt(robot, rng, count=3):
    geom = SteeredGeometry(robot)
    for q, v, tau in _states(robot, rng, count):
        qdot = robot.qdot(q, v)
        A, _ = geom.rows(q, qdot)
        assert np.abs(A @ qdot).max() < 1e-12  # no slip at any contact, coordinated wheels' lateral rows included
        ref = kkt_qddot(robot, geom, q, v, tau)
        got = robot.constrained_acceleration(q, v, tau)
        assert np.abs(got - ref).max() < 1e-9 * max(1.0, np.abs(ref).max())


@pytest.mark.parametrize("name", ["car_2dof", "swerve_2dof", "pr2_base_2dof"])
def test_bundled_steered_bases_match_a_kkt_solve_from_the_contact_points(name, rng):
    robot = mm_dyn.load(name)
    _check_against_kkt(robot, rng)
    delta = (robot.constraint.delta_m, robot.constraint.delta_s)
    assert delta == {"car_2dof": (1, 1), "swerve_2dof": (1, 2), "pr2_base_2dof": (1, 2)}[name]
    # the Pinocchio-based basis agrees with the closed form, A F = 0
    q = robot.random_configuration(rng)
    np.testing.assert_allclose(robot.F(q), robot.constraint.basis_general(q), atol=1e-10)


def test_class_2_1_and_a_tricycle_match_the_kkt_solve(tmp_path, rng):
    robot = class_21(tmp_path)
    assert (robot.constraint.delta_m, robot.constraint.delta_s) == (2, 1)
    assert set(robot.reduced_velocity_names) >= {"platform_yaw", "drive_joint", "steer_joint"}
    _check_against_kkt(robot, rng, 2)
    trike = tricycle()
    assert (trike.constraint.delta_m, trike.constraint.delta_s) == (1, 1)
    _check_against_kkt(trike, rng, 2)


def test_ackermann_angles_follow_the_closed_form():
    """The front-right angle of the car satisfies cot(β_r) - cot(β_l) = track / wheelbase (Ackermann)."""
    robot = mm_dyn.load("car_2dof")
    q = robot.neutral()
    iL, iR = robot.index("front_left_steer_joint"), robot.index("front_right_steer_joint")
    for beta in (0.3, -0.45, 0.05):
        q[iL] = beta
        q = robot.consistent_steering(q)
        track, wheelbase = 0.44, 0.5
        assert abs(1 / math.tan(q[iR]) - 1 / math.tan(q[iL]) - track / wheelbase) < 1e-12


def test_a_simulated_run_does_not_slip():
    """Drive the swerve base along a curve for 0.6 s, steering as it goes: no contact slips (1e-8 m/s)."""
    robot = mm_dyn.load("swerve_2dof")
    geom = SteeredGeometry(robot)
    cols = {n: robot.input_names.index(n) for n in ("fl_steer_joint", "rr_steer_joint", "fl_wheel_joint")}
    vi = {n: robot.reduced_velocity_names.index(n) for n in cols}

    def controller(t, q, v):
        tau = np.zeros(robot.nu)
        tau[cols["fl_wheel_joint"]] = 2.0 * (8.0 - v[vi["fl_wheel_joint"]])
        tau[cols["fl_steer_joint"]] = 0.02 * (0.8 * math.sin(2 * t) - v[vi["fl_steer_joint"]])
        tau[cols["rr_steer_joint"]] = 0.02 * (-0.5 - v[vi["rr_steer_joint"]])
        return tau

    q0 = robot.consistent_steering(robot.neutral())
    traj = mm_dyn.simulate(robot, controller, q0, np.zeros(robot.nv), 0.6, 5e-3)
    slip = max(
        np.abs(geom.rows(q, robot.qdot(q, v))[0][: 2 * 4] @ robot.qdot(q, v)).max()
        for q, v in zip(traj.q, traj.v, strict=True)
    )
    assert slip < 1e-8
    assert np.hypot(*traj.q[-1, :2]) > 0.1  # it moved
    assert abs(traj.q[-1, robot.index("rr_steer_joint")]) > 0.05  # and steered


@pytest.mark.parametrize("name", ["car_2dof", "swerve_2dof"])
def test_derivatives_match_central_differences(name, rng):
    robot = mm_dyn.load(name)
    q, v, tau = next(_states(robot, rng, 1))
    d = robot.forward_dynamics_derivatives(q, v, tau)
    Jq, Jv, Jt = _differences(robot, q, v, tau, "full")
    assert max(rel(d.dvdot_dq, Jq), rel(d.dvdot_dv, Jv), rel(d.dvdot_dtau, Jt)) < 1e-6


@pytest.mark.slow
@pytest.mark.parametrize("name", ["car_2dof", "swerve_2dof", "pr2_base_2dof", "class_21"])
def test_derivatives_of_every_variant_match_central_differences(name, rng, tmp_path):
    robot = class_21(tmp_path) if name == "class_21" else mm_dyn.load(name)
    for variant in ("full", "no_coupling", "decoupled"):
        q, v, tau = next(_states(robot, rng, 1))
        d = robot.forward_dynamics_derivatives(q, v, tau, model=variant)
        Jq, Jv, Jt = _differences(robot, q, v, tau, variant)
        assert max(rel(d.dvdot_dq, Jq), rel(d.dvdot_dv, Jv), rel(d.dvdot_dtau, Jt)) < 1e-6


def test_inconsistent_steering_names_the_wheels():
    robot = mm_dyn.load("swerve_2dof")
    q = robot.neutral()
    q[robot.index("fr_steer_joint")] = 0.3
    with pytest.raises(mm_dyn.InconsistentSteeringError, match=r"'fr_steer_joint'.*consistent_steering"):
        robot.F(q)
    np.testing.assert_allclose(robot.consistent_steering(q)[robot.index("fr_steer_joint")], 0.0, atol=1e-12)


def test_bad_steered_wheels_are_clear_errors(tmp_path):
    platform = mm_dyn.SteeredPlatform([SW(steer="steer_joint", wheel="drive_joint")], casters=CASTERS)
    locked = ["left_wheel_joint", "right_wheel_joint"]
    with pytest.raises(mm_dyn.WheelError, match=r"'steer_joint'.*not vertical"):
        mm_dyn.load(_one_steered_wheel(tmp_path, "0.2 0 1"), platform, "tool", locked_joints=locked)
    # a steered wheel whose "steering joint" does not carry it
    with pytest.raises(mm_dyn.WheelError, match=r"'left_wheel_joint'.*carried directly by its steering joint"):
        mm_dyn.load(
            _one_steered_wheel(tmp_path),
            mm_dyn.SteeredPlatform([SW(steer="steer_joint", wheel="left_wheel_joint")], casters=CASTERS),
            "tool",
            locked_joints=["right_wheel_joint", "drive_joint"],
        )
    with pytest.raises(mm_dyn.JointNotFoundError, match="no_such_steer"):
        mm_dyn.load(
            "car_2dof",
            mm_dyn.CarLike(
                "rear_left_wheel_joint",
                "rear_right_wheel_joint",
                ("no_such_steer", "front_left_wheel_joint"),
                ("front_right_steer_joint", "front_right_wheel_joint"),
            ),
        )
    # a plain Wheel on a steering joint points to SteeredWheel
    with pytest.raises(mm_dyn.WheelError, match="SteeredWheel"):
        mm_dyn.load("car_2dof", mm_dyn.DifferentialDrive("front_left_wheel_joint", "front_right_wheel_joint"))
    with pytest.raises(mm_dyn.InvalidArgumentError, match="wheel"):
        SW(steer="s", wheel=("a", "b", "c"))


def test_an_ackermann_pair_whose_axles_do_not_meet_is_refused(tmp_path):
    """The front-left steering axis moved onto the rear axle line: no ICR for the front-right wheel."""
    text = CAR.read_text().replace('<origin xyz="0.25 0.22 0.1"', '<origin xyz="-0.25 0.5 0.1"')
    bad = tmp_path / "bad_car.urdf"
    bad.write_text(text)
    with pytest.raises(mm_dyn.PlatformError, match=r"'rear_left_wheel_joint' and 'front_left_steer_joint' coincide"):
        mm_dyn.load(bad, mm_dyn.bundled.BUNDLED["car_2dof"].platform, "tool")


def test_pr2_modules_declared_as_casters_say_what_to_pass():
    """The issue's attempt: PR2-type modules as Caster(..., actuated=True) with one of their two wheels."""
    casters = [
        mm_dyn.Caster(swivel=f"{m}_caster_rotation_joint", wheel=f"{m}_caster_l_wheel_joint", actuated=True)
        for m in ("fl", "fr", "bl", "br")
    ]
    with pytest.raises(mm_dyn.WheelError, match=r"steering module: SteeredWheel\(steer=..., wheel=\(left, right\)\)"):
        mm_dyn.load("pr2_base_2dof", mm_dyn.Omnidirectional([], casters=casters), "tool")


def test_a_base_that_cannot_be_described_has_no_constraint_count():
    with pytest.raises(mm_dyn.PlatformError) as err:
        wheels = [mm_dyn.Wheel("left_wheel_joint", "conventional"), mm_dyn.Wheel("right_wheel_joint", "conventional")]
        mm_dyn.load("planar_2dof", mm_dyn.Omnidirectional(wheels))
    msg = str(err.value)
    assert "left_wheel_joint" in msg and "constraints on" not in msg and "SteeredPlatform" in msg


def test_a_steering_joint_written_as_fixed_is_named_as_fixed_not_unknown(tmp_path):
    """A fixed steering joint exists in the URDF: the error says it is fixed, not that it is unknown."""
    rr = random_robot(0, kind="steered_casters")
    text, count = re.subn(r'(<joint name="steered_steer" type=")\w+(")', r"\1fixed\2", rr.urdf)
    assert count == 1
    path = tmp_path / "fixed_steering.urdf"
    path.write_text(text)
    with pytest.raises(mm_dyn.WheelError, match=r"steered_steer.*fixed joint.*revolute or continuous"):
        mm_dyn.load(path, **rr.load_kwargs())


@pytest.mark.parametrize("name", ["car_2dof", "swerve_2dof", "pr2_base_2dof"])
def test_a_nan_coordinate_is_named_not_taken_for_a_singular_steering(name):
    """A NaN steering angle makes A_d(β) NaN, which the solve would report as singular: the call names q."""
    robot = mm_dyn.load(name)
    q, v, tau = robot.neutral(), np.zeros(robot.nv), np.zeros(robot.nu)
    for i, coord in enumerate(robot.coordinate_names):
        bad = q.copy()
        bad[i] = np.nan
        for call in (robot.forward_dynamics, robot.forward_dynamics_derivatives, robot.linearize):
            with pytest.raises(mm_dyn.NonFiniteError, match=re.escape(coord)):
                call(bad, v, tau)
