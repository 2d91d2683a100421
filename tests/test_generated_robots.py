"""Property tests over generated mobile manipulators (mm_dyn.testing.random_robot), with Hypothesis.

Every robot is drawn from a seed (and a wheel arrangement): a failure's report names the seed,
and ``random_robot(seed, kind=...)`` rebuilds that robot exactly. Each claim is checked against
a reference written here: the constraint rows against the basis, the reduced dynamics against a
KKT solve of the constrained equations of motion, energy balance of simulations, the analytic
derivatives and linearisation against central differences, the Crocoddyl action model against
Crocoddyl's NumDiff, the ground-contact wrench against Pinocchio's rate of centroidal
momentum. The thorough sweep (``-m slow``) runs 5,000 robots.
"""

from __future__ import annotations

import functools
import math
import warnings

import numpy as np
import pytest
from hypothesis import example, given, note, settings
from hypothesis import strategies as st
from scipy.integrate import simpson

import mm_dyn
from mm_dyn.testing import ARM_JOINT_KINDS, ARRANGEMENTS, random_robot
from mm_dyn.urdf_validation import URDFWarning, validate_urdf_xml

from .conftest import hypothesis_examples
from .derivative_checks import central, rel

SEEDS = st.integers(min_value=0, max_value=2**31 - 1)
KINDS = st.sampled_from(sorted(ARRANGEMENTS))


@functools.lru_cache(maxsize=64)
def _robot(seed: int, kind: str, friction: bool = True) -> mm_dyn.MobileManipulator:
    return random_robot(seed, kind=kind).load(friction=friction)


def _state(robot, seed: int, speed: float = 1.0):
    rng = np.random.default_rng(seed + 1)
    q = robot.random_configuration(rng)
    return q, speed * rng.normal(size=robot.nv), rng.normal(size=robot.nu)


def _input_matrix(robot) -> np.ndarray:
    """E ∈ R^{n×nu}: the generalized force of the inputs, E τ."""
    E = np.zeros((robot.n, robot.nu))
    E[robot.input_indices, np.arange(robot.nu)] = 1.0
    return E


# -- the generator itself --------------------------------------------------------------------------
def test_generator_is_deterministic_valid_and_covers_every_kind():
    kinds, joints, features = set(), set(), set()
    for seed in range(40):
        rr = random_robot(seed)
        assert random_robot(seed).urdf == rr.urdf
        with warnings.catch_warnings():
            warnings.simplefilter("error", URDFWarning)  # every inertia obeys the triangle inequality
            validate_urdf_xml(rr.urdf, rr.name)
        kinds.add(rr.arrangement)
        joints.update(kind for kind in ARM_JOINT_KINDS if f'type="{kind}"' in rr.urdf)
        features.update(
            name
            for name, present in (
                ("mimic", rr.mimics),
                ("locked", rr.locked_joints),
                ("passive", rr.passive_joints),
                ("massless", rr.massless_links),
                ("casters", "caster" in rr.urdf),
                ("several arms", "arm1_joint0" in rr.urdf),
                ("steered wheels", "_steer" in rr.urdf),
                ("two-wheel modules", "_wheel_l" in rr.urdf),
            )
            if present
        )
    assert kinds == set(ARRANGEMENTS)
    assert joints == set(ARM_JOINT_KINDS)
    assert features == {
        "mimic",
        "locked",
        "passive",
        "massless",
        "casters",
        "several arms",
        "steered wheels",
        "two-wheel modules",
    }


@given(seed=SEEDS, kind=KINDS)
@settings(max_examples=hypothesis_examples(10))
def test_generated_inertias_are_physical_and_the_model_reads_them(seed, kind):
    """Every body: mass > 0, inertia about the COM positive definite with the triangle inequality."""
    rr = random_robot(seed, kind=kind)
    robot = _robot(seed, kind)
    for inertia in list(robot.model.inertias)[4:]:
        if inertia.mass == 0:
            continue
        moments = np.linalg.eigvalsh(inertia.inertia)
        assert moments[0] > 0
        assert moments[2] <= moments[0] + moments[1] + 1e-12 * moments[2]
    # the masses Pinocchio read sum to the URDF's
    total = sum(float(x.split('"')[0]) for x in rr.urdf.split('<mass value="')[1:])
    assert sum(i.mass for i in robot.model.inertias) == pytest.approx(total, rel=1e-12)


# -- constraints ---------------------------------------------------------------------------------
@given(seed=SEEDS, kind=KINDS)
@settings(max_examples=hypothesis_examples(40))
@example(seed=11, kind="mecanum")  # a passive arm joint beside over-actuated wheels (defect 1)
def test_constraint_rows_annihilate_the_basis_with_full_rank(seed, kind):
    """A(q) F(q) = 0, rank A = k, rank F = nv = n - k, F = I on the independent coordinates; τ ∘ v' = id."""
    robot = _robot(seed, kind)
    q, v, tau = _state(robot, seed)
    A, F = robot.constraint_matrix(q), robot.F(q)
    assert A.shape == (robot.k, robot.n) and F.shape == (robot.n, robot.nv)
    assert np.abs(A @ F).max() <= 1e-10 * max(1.0, np.abs(A).max() * np.abs(F).max())
    assert robot.nv == robot.n - robot.k
    assert np.linalg.matrix_rank(A) == robot.k
    assert np.linalg.matrix_rank(F) == robot.nv
    np.testing.assert_allclose(F[robot.independent_indices], np.eye(robot.nv), rtol=0, atol=1e-12)
    # forward then inverse dynamics: the same generalized force S τ (and τ itself where S has full column rank)
    red = robot.reduced_dynamics(q, v)
    vdot = robot.forward_dynamics(q, v, tau)
    tau2 = robot.inverse_dynamics(q, v, vdot)
    scale = max(1.0, np.abs(red.S @ tau).max(), np.abs(red.C).max())
    np.testing.assert_allclose(red.S @ tau2, red.S @ tau, rtol=0, atol=1e-8 * scale)
    np.testing.assert_allclose(robot.forward_dynamics(q, v, tau2), vdot, rtol=1e-7, atol=1e-7 * np.abs(vdot).max())
    if np.linalg.matrix_rank(red.S) == robot.nu:
        np.testing.assert_allclose(tau2, tau, rtol=0, atol=1e-7 * max(1.0, np.abs(tau).max()))


@given(seed=SEEDS, kind=KINDS)
@settings(max_examples=hypothesis_examples(30))
def test_reduced_dynamics_match_an_independent_kkt_solve(seed, kind):
    """q'' of K v' = S τ + C equals the KKT solve of M q'' + h = E τ + Aᵀλ, A q'' + A' q' = 0."""
    robot = _robot(seed, kind)
    q, v, tau = _state(robot, seed)
    qdot = robot.qdot(q, v)
    M, h, A = robot.mass_matrix(q), robot.bias_forces(q, qdot), robot.constraint_matrix(q)
    eps = 1e-6  # A' q' by central differences along the motion q(t) = q + t q'
    Adot_qdot = (robot.constraint_matrix(q + eps * qdot) - robot.constraint_matrix(q - eps * qdot)) @ qdot / (2 * eps)
    n, k = robot.n, robot.k
    kkt = np.block([[M, A.T], [A, np.zeros((k, k))]])
    rhs = np.concatenate([_input_matrix(robot) @ tau - h, -Adot_qdot])
    qddot_kkt = np.linalg.solve(kkt, rhs)[:n]
    qddot = robot.constrained_acceleration(q, v, tau)
    assert rel(qddot, qddot_kkt) < 1e-6, f"random_robot({seed}, kind={kind!r})"


@given(seed=SEEDS, kind=KINDS)
@settings(max_examples=hypothesis_examples(10))
def test_tiny_and_huge_link_masses_keep_the_kkt_identity(seed, kind):
    """Links of 1 g to 1 t (inertias over ~10 decades): A F = 0, S τ round trip and the KKT solve still hold."""
    robot = random_robot(seed, kind=kind, mass_range=(1e-3, 1e3)).load()
    q, v, tau = _state(robot, seed)
    A, F = robot.constraint_matrix(q), robot.F(q)
    assert np.abs(A @ F).max() <= 1e-10 * max(1.0, np.abs(A).max() * np.abs(F).max())
    red = robot.reduced_dynamics(q, v)
    tau2 = robot.inverse_dynamics(q, v, red.forward(tau))
    assert np.abs(red.S @ (tau2 - tau)).max() <= 1e-8 * max(1.0, np.abs(red.S @ tau).max())
    qdot = F @ v
    eps = 1e-6
    Adot_qdot = (robot.constraint_matrix(q + eps * qdot) - robot.constraint_matrix(q - eps * qdot)) @ qdot / (2 * eps)
    kkt = np.block([[robot.mass_matrix(q), A.T], [A, np.zeros((robot.k, robot.k))]])
    rhs = np.concatenate([_input_matrix(robot) @ tau - robot.bias_forces(q, qdot), -Adot_qdot])
    assert rel(robot.constrained_acceleration(q, v, tau), np.linalg.solve(kkt, rhs)[: robot.n]) < 1e-6


def test_inverse_dynamics_with_a_passive_joint_beside_over_actuated_wheels():
    """Defect 1: S square but rank-deficient (4 mecanum inputs for 3 base rates, one passive arm joint).

    inverse_dynamics raised SingularConfigurationError for every v', also for the accelerations the
    inputs produce; it now gives the least-norm τ for those, and names the under-actuation otherwise.
    """
    rr = random_robot(11, kind="mecanum")
    assert rr.passive_joints
    robot = rr.load()
    q, v, tau = _state(robot, 11)
    red = robot.reduced_dynamics(q, v)
    assert red.S.shape[0] == red.S.shape[1] and np.linalg.matrix_rank(red.S) == robot.nv - 1
    vdot = red.forward(tau)
    tau2 = robot.inverse_dynamics(q, v, vdot)
    np.testing.assert_allclose(red.S @ tau2, red.S @ tau, rtol=0, atol=1e-9 * np.abs(red.S @ tau).max())
    np.testing.assert_allclose(tau2, np.linalg.pinv(red.S) @ (red.K @ vdot - red.C), rtol=0, atol=1e-9)
    passive = robot.reduced_velocity_names.index(rr.passive_joints[0])
    unreachable = vdot.copy()
    unreachable[passive] += 1.0  # the passive joint's acceleration is not the inputs' to set
    with pytest.raises(mm_dyn.InvalidArgumentError, match="under-actuated"):
        robot.inverse_dynamics(q, v, unreachable)


# -- energy --------------------------------------------------------------------------------------
@given(seed=SEEDS, kind=KINDS, friction=st.booleans())
@settings(max_examples=hypothesis_examples(6))
@example(seed=314577, kind="differential_drive", friction=True)  # damping rates of ~100/s: Simpson, not trapezoid
@example(seed=203757, kind="swerve", friction=False)  # through the chart singularity at t = 0.077 s
def test_unforced_simulation_balances_energy(seed, kind, friction):
    """E(b) - E(a) = -∫_a^b q'ᵀ D q' dt (zero without damping) for an unforced RK4 run.

    A steered base's reduced coordinates are singular where the instantaneous centre of rotation
    crosses the drive wheel's contact (Swerve's docstring): cond A_d spikes there, and a run through
    that point loses energy (2.7 % in 0.1 s for swerve seed 203757, the same run with another
    drive= wheel keeps it to 3e-13). The balance is then asserted on the run before and after it.
    """
    robot = _robot(seed, kind, friction)
    q, v, _ = _state(robot, seed, speed=0.5)
    traj = mm_dyn.simulate(robot, None, q, v, t_final=0.1, dt=2.5e-4)
    energy = traj.energy()
    power = traj.dissipated_power()
    scale = max(1.0, float(np.abs(energy).max()), robot.kinetic_energy(q, robot.qdot(q, v)))
    last = len(traj.t) - 1
    segments = [(0, last)]
    balance = energy[-1] - energy[0] + float(simpson(power, x=traj.t))
    if robot.steered and abs(balance) >= 1e-5 * scale:  # the whole run is asserted unless it crossed the point
        dep = robot.constraint.dependent_indices
        cond = np.array([np.linalg.cond(robot.constraint_matrix(x)[:, dep]) for x in traj.q])
        spike = np.flatnonzero(cond > 100 * np.median(cond))
        if spike.size:
            note(f"chart singularity at t = {traj.t[spike[0]]:.4g}-{traj.t[spike[-1]]:.4g} s (cond {cond.max():.3g})")
            segments = [(a, b) for a, b in ((0, spike[0] - 1), (spike[-1] + 1, last)) if b - a >= 2]
    for a, b in segments:
        lost = float(simpson(power[a : b + 1], x=traj.t[a : b + 1]))
        assert abs(energy[b] - energy[a] + lost) < 1e-5 * scale, (traj.t[a], traj.t[b])
    if not friction:
        assert not np.any(power)
    assert np.abs(traj.constraint_violation()).max() < 1e-8


# -- derivatives ---------------------------------------------------------------------------------
@given(seed=SEEDS, kind=KINDS, variant=st.sampled_from(["full", "no_coupling", "decoupled"]))
@settings(max_examples=hypothesis_examples(12))
@example(seed=116, kind="differential_drive", variant="decoupled")  # a zero block, differenced to 1.7e-8
def test_forward_dynamics_derivatives_match_central_differences(seed, kind, variant):
    robot = _robot(seed, kind)
    q, v, tau = _state(robot, seed)
    d = robot.forward_dynamics_derivatives(q, v, tau, model=variant)
    fd = robot.forward_dynamics
    h = 1e-6
    # relative to the difference quotient, with a floor at its rounding noise ~ 1e-16 |v'| / h: a block
    # that is zero analytically (the decoupled variant's ∂v'/∂q) is differenced to ~1e-8, not to 0
    floor = 1e-7 * max(1.0, float(np.abs(d.vdot).max()))

    def close(analytic, differenced, tol):
        return np.linalg.norm(analytic - differenced) <= tol * np.linalg.norm(differenced) + floor

    assert close(d.dvdot_dq, central(lambda x: fd(x, v, tau, model=variant), q, h), 1e-5)
    assert close(d.dvdot_dv, central(lambda x: fd(q, x, tau, model=variant), v, h), 1e-5)
    assert close(d.dvdot_dtau, central(lambda x: fd(q, v, x, model=variant), tau, h), 1e-6)


@given(seed=SEEDS, kind=KINDS)
@settings(max_examples=hypothesis_examples(12))
def test_linearize_matches_differences_of_the_state_derivative(seed, kind):
    robot = _robot(seed, kind)
    q, v, tau = _state(robot, seed)
    n = robot.n

    def f(x, u):
        return np.concatenate([robot.qdot(x[:n], x[n:]), robot.forward_dynamics(x[:n], x[n:], u)])

    x = np.concatenate([q, v])
    lin = robot.linearize(q, v, tau)
    np.testing.assert_allclose(lin.f, f(x, tau), rtol=1e-10, atol=1e-10)
    assert rel(lin.A, central(lambda y: f(y, tau), x, 1e-6)) < 1e-5
    assert rel(lin.B, central(lambda u: f(x, u), tau, 1e-6)) < 1e-6


@given(seed=SEEDS, kind=KINDS)
@settings(max_examples=hypothesis_examples(3))
def test_crocoddyl_action_model_calc_diff_matches_numdiff(seed, kind):
    crocoddyl = pytest.importorskip("crocoddyl")  # a test dependency; the skip names it if absent
    from mm_dyn.optimal_control import (  # noqa: PLC0415
        FramePositionCost,
        TorqueRegularization,
        VelocityRegularization,
        differential_action_model,
    )

    from .derivative_checks import numdiff_errors  # noqa: PLC0415

    robot = _robot(seed, kind)
    costs = [FramePositionCost([0.5, 0.2, 0.4], 10.0), TorqueRegularization(1e-2), VelocityRegularization(1e-2)]
    model = differential_action_model(robot, costs)
    numdiff = crocoddyl.DifferentialActionModelNumDiff(model)
    q, v, tau = _state(robot, seed)
    x = np.concatenate([q, v])
    data, ndata = model.createData(), numdiff.createData()
    errors = numdiff_errors(model, numdiff, data, ndata, x, tau)
    np.testing.assert_allclose(data.xout, robot.forward_dynamics(q, v, tau), rtol=1e-9, atol=1e-9)
    assert max(errors.values()) < 1e-4, errors


# -- ground contact ------------------------------------------------------------------------------
@given(seed=SEEDS, kind=KINDS)
@settings(max_examples=hypothesis_examples(12))
def test_contact_wrench_balances_the_rate_of_momentum(seed, kind):
    """Σ f_i = m (a_G - g) and Σ r_i × f_i = c × m (a_G - g) + L̇_G (Newton-Euler, Pinocchio's centroidal terms)."""
    import pinocchio as pin  # noqa: PLC0415

    robot = _robot(seed, kind)
    q, v, tau = _state(robot, seed)
    try:
        forces = robot.ground_forces(q, v, tau)
    except mm_dyn.PlatformError as exc:  # two contacts: no support polygon, the documented error
        assert "fewer than three" in str(exc) and len(robot.contacts()) < 3
        return
    qddot = robot.constrained_acceleration(q, v, tau)
    model = robot.model
    data = model.createData()
    rate = pin.computeCentroidalMomentumTimeVariation(model, data, robot.to_pinocchio(q), robot.qdot(q, v), qddot)
    mass = sum(inertia.mass for inertia in model.inertias)
    force = rate.linear - mass * model.gravity.linear
    moment = np.cross(data.com[0], force) + rate.angular
    np.testing.assert_allclose(forces.force, force, rtol=0, atol=1e-9 * np.abs(force).max())
    np.testing.assert_allclose(forces.moment, moment, rtol=0, atol=1e-9 * max(1.0, np.abs(moment).max()))
    np.testing.assert_allclose(forces.normal.sum(), force[2], rtol=1e-9)


# -- steered and skid-steer bases ---------------------------------------------------------------
STEERED_KINDS = ("car_like", "steered_casters", "swerve")


@given(seed=SEEDS, kind=st.sampled_from(STEERED_KINDS))
@settings(max_examples=hypothesis_examples(8))
def test_steered_contacts_do_not_slip_and_match_a_kkt_solve_from_the_contact_points(seed, kind):
    """Every contact (the coordinated wheels' lateral rows included) has zero velocity at a steering-consistent
    state, and q'' equals the KKT solve with rows written from the contact points, the ICR in Cramer's form
    (tests/steered_truth.py) and the URDF's mimic joints (q'_m = multiplier q'_primary)."""
    from .steered_truth import SteeredGeometry  # noqa: PLC0415

    rr = random_robot(seed, kind=kind)
    robot = _robot(seed, kind)
    q, v, tau = _state(robot, seed)
    assert np.array_equal(robot.consistent_steering(q), q)  # random_configuration is steering-consistent
    geometry = SteeredGeometry(robot)
    qdot = robot.qdot(q, v)
    A, drift = geometry.rows(q, qdot)
    for mimic in rr.mimics:
        row = np.zeros(robot.n)
        row[robot.index(mimic.joint)], row[robot.index(mimic.primary)] = 1.0, -mimic.multiplier
        A, drift = np.vstack([A, row]), np.append(drift, 0.0)
    assert np.abs(A @ qdot).max() < 1e-10 * max(1.0, np.abs(qdot).max())
    u, sv, _ = np.linalg.svd(A, full_matrices=False)  # the contact rows are dependent (a caster's, a module's)
    keep = sv > 1e-9 * sv.max()
    A, drift = u[:, keep].T @ A, u[:, keep].T @ drift
    k = A.shape[0]
    assert k == robot.k  # as many independent rows as the model's constraint
    kkt = np.block([[robot.mass_matrix(q), A.T], [A, np.zeros((k, k))]])
    rhs = np.concatenate([_input_matrix(robot) @ tau - robot.bias_forces(q, qdot), -drift])
    ref = np.linalg.solve(kkt, rhs)[: robot.n]
    got = robot.constrained_acceleration(q, v, tau)
    assert np.abs(got - ref).max() < 1e-9 * max(1.0, np.abs(ref).max()), f"random_robot({seed}, kind={kind!r})"


@given(seed=SEEDS, kind=st.sampled_from(("car_like", "swerve")), offset=st.floats(0.05, 1.0))
@settings(max_examples=hypothesis_examples(6))
def test_a_coordinated_steering_angle_off_the_icr_is_named_and_restored(seed, kind, offset):
    """F refuses a coordinated steering angle turned off the ICR, naming its joint; consistent_steering restores it."""
    robot = _robot(seed, kind)
    q, _, _ = _state(robot, seed)
    coordinated = [s for s in robot.steered if not s.independent]
    assert len(coordinated) == (1 if kind == "car_like" else len(robot.steered) - 2)
    np.testing.assert_array_equal(robot.consistent_steering(q), q)
    for s in coordinated:
        bad = q.copy()
        bad[s.steer_index] += offset  # less than a quarter turn: q's angle is the nearest consistent one
        with pytest.raises(mm_dyn.InconsistentSteeringError, match="consistent_steering") as info:
            robot.F(bad)
        assert info.value.joint == s.steer
        np.testing.assert_allclose(robot.consistent_steering(bad), q, rtol=0, atol=1e-9)


@given(seed=SEEDS)
@settings(max_examples=hypothesis_examples(6))
def test_skid_steer_velocities_follow_the_written_icr_model(seed):
    """q' = F v obeys Mandow et al.'s model written here from the wheel placements and the spec's α, x_0."""
    import pinocchio as pin  # noqa: PLC0415

    rr = random_robot(seed, kind="skid_steer")
    robot = _robot(seed, "skid_steer")
    spec = rr.platform
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))  # the platform frame is the world frame at q = 0
    y = {j: data.oMi[model.getJointId(j)].translation[1] for j in (*spec.left, *spec.right)}
    y_l, y_r = np.mean([y[j] for j in spec.left]), np.mean([y[j] for j in spec.right])
    track = spec.effective_track if spec.effective_track is not None else spec.track_factor * (y_l - y_r)
    q, v, _ = _state(robot, seed)
    qdot = robot.qdot(q, v)
    c, s = math.cos(q[2]), math.sin(q[2])
    forward, lateral, yaw_rate = c * qdot[0] + s * qdot[1], -s * qdot[0] + c * qdot[1], qdot[2]

    def rim(j):  # a wheel of radius r turning about its axle a at θ' moves its centre along a × z at r θ'
        jid = model.getJointId(j)
        axle = data.oMi[jid].rotation @ np.asarray(data.joints[jid].S).reshape(6, -1)[3:, 0]
        return radius[j] * qdot[robot.index(j)] * np.cross(axle, [0.0, 0.0, 1.0])[0]

    radius = {w.joint: w.radius for w in robot.wheels}
    v_l, v_r = [rim(j) for j in spec.left], [rim(j) for j in spec.right]
    scale = max(1.0, np.abs(qdot).max())
    np.testing.assert_allclose(v_l, v_l[0], atol=1e-12 * scale)  # the wheels of a side turn together
    np.testing.assert_allclose(v_r, v_r[0], atol=1e-12 * scale)
    assert abs(yaw_rate - (v_r[0] - v_l[0]) / track) < 1e-12 * scale
    assert abs(forward - 0.5 * (y_l + y_r) * yaw_rate - 0.5 * (v_l[0] + v_r[0])) < 1e-12 * scale
    assert abs(lateral + spec.icr_offset * yaw_rate) < 1e-12 * scale


# -- arrangements without a valid model ---------------------------------------------------------
DEFECTS = [(kind, defect) for kind, entry in sorted(ARRANGEMENTS.items()) for defect in sorted(entry.defects)]
SPEC_DEFECTS = {"one_wheel_side"}


@pytest.mark.parametrize(("kind", "defect"), DEFECTS)
def test_a_layout_without_a_valid_model_raises_its_documented_error(kind, defect):
    for seed in range(3):
        rr = random_robot(seed, kind=kind, defect=defect)
        # a defect of the spec itself (a skid-steer side with one wheel) is refused by the spec's constructor
        assert (rr.platform is None) == (rr.spec_error is not None) == (defect in SPEC_DEFECTS)
        with pytest.raises(rr.expected_error) as info:
            rr.load()
        assert isinstance(info.value, mm_dyn.MmDynError)
        named = set(rr.wheel_joints)
        assert any(name in str(info.value) for name in named) or "axle" in str(info.value), str(info.value)


def test_generator_rejects_bad_options_with_the_valid_ones():
    with pytest.raises(mm_dyn.InvalidArgumentError, match="differential_drive"):
        random_robot(0, kind="tank")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="zero_trail"):
        random_robot(0, kind="differential_drive", defect="nope")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="non-negative"):
        random_robot(-1)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="subset"):
        random_robot(0, joint_kinds=["floating"])
    with pytest.raises(mm_dyn.InvalidArgumentError, match="one_wheel_side"):
        random_robot(0, kind="skid_steer", defect="tilted_steering")
    from mm_dyn.testing import steered_module  # noqa: PLC0415

    with pytest.raises(mm_dyn.InvalidArgumentError, match="two-wheel module"):
        steered_module(None, "m", (0.0, 0.0), 0.05, 0.0, wheels=3)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="revolute"):
        steered_module(None, "m", (0.0, 0.0), 0.05, 0.0, kind="prismatic")


def test_a_user_registered_arrangement_is_drawn_and_loads():
    from mm_dyn import testing  # noqa: PLC0415

    def single_axle_omni(rng, b, defect):
        r = 0.05
        names = [b.wheel(f"w{i}", (0.3 * math.cos(a), 0.3 * math.sin(a), r), (math.cos(a), math.sin(a), 0.0), r)
                 for i, a in enumerate((0.0, 2.1, 4.2))]  # fmt: skip
        return mm_dyn.Omnidirectional(names)

    testing.register_arrangement("test_three_omni", single_axle_omni)
    try:
        robot = random_robot(4, kind="test_three_omni").load()
        q, _, _ = _state(robot, 4)
        assert np.abs(robot.constraint_matrix(q) @ robot.F(q)).max() < 1e-12
        with pytest.raises(mm_dyn.InvalidArgumentError, match="taken"):
            testing.register_arrangement("test_three_omni", single_axle_omni)
    finally:
        del testing.ARRANGEMENTS["test_three_omni"]


# -- the thorough sweep --------------------------------------------------------------------------
SWEEP = 5000


@pytest.mark.slow
def test_thorough_sweep_of_five_thousand_robots():
    """Seeds 0..4999: load, A F = 0 with full rank, S τ round trip, the KKT solve (cheap checks only)."""
    failures = []
    for seed in range(SWEEP):
        rr = random_robot(seed)
        try:
            robot = rr.load()
            q, v, tau = _state(robot, seed)
            A, F = robot.constraint_matrix(q), robot.F(q)
            assert np.abs(A @ F).max() <= 1e-10 * max(1.0, np.abs(A).max() * np.abs(F).max())
            assert np.linalg.matrix_rank(F) == robot.nv == robot.n - robot.k
            red = robot.reduced_dynamics(q, v)
            tau2 = robot.inverse_dynamics(q, v, red.forward(tau))
            assert np.abs(red.S @ (tau2 - tau)).max() <= 1e-7 * max(1.0, np.abs(red.S @ tau).max())
            qdot = F @ v
            M, h = robot.mass_matrix(q), robot.bias_forces(q, qdot)
            e = 1e-6
            Ad = (robot.constraint_matrix(q + e * qdot) - robot.constraint_matrix(q - e * qdot)) @ qdot / (2 * e)
            kkt = np.block([[M, A.T], [A, np.zeros((robot.k, robot.k))]])
            sol = np.linalg.solve(kkt, np.concatenate([_input_matrix(robot) @ tau - h, -Ad]))[: robot.n]
            assert rel(robot.constrained_acceleration(q, v, tau), sol) < 1e-6
        except Exception as exc:  # collect every failing seed, then report them together
            failures.append(f"random_robot({seed}) [{rr.arrangement}]: {type(exc).__name__}: {exc}"[:300])
    assert not failures, f"{len(failures)} of {SWEEP} robots failed:\n" + "\n".join(failures[:20])
