"""Cost of mm-dyn's dynamics calls beside raw Pinocchio on the same model, in one run.

Prints µs per call of ``forward_dynamics``, ``reduced_dynamics`` (all reduced
terms K, S, C, F, F'v), ``mass_matrix``, next to ``pin.aba`` and ``pin.crba`` on
the same Pinocchio model, and plant-only RK4 steps per second; then
``forward_dynamics_derivatives`` (∂v'/∂q, ∂v'/∂v, ∂v'/∂τ of the constrained model)
and ``linearize`` next to ``pin.computeABADerivatives`` of the unconstrained model.

Run: ``python benchmarks/bench_dynamics.py [--number N]``; ``--derivatives`` prints the derivatives table alone.
"""

from __future__ import annotations

import argparse
import math
import timeit

import numpy as np
import pinocchio as pin

import mm_dyn


def robots():
    names = ("planar_2dof", "omni_3dof", "omni_3dof_real", "mecanum_5dof", "caster_2dof")
    for name in (*names, "car_2dof", "swerve_2dof", "pr2_base_2dof"):
        yield name, mm_dyn.load(name)
    path, dirs = mm_dyn.example_robot_data_urdf("tiago")
    yield (
        "tiago",
        mm_dyn.load(
            path,
            platform=mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint"),
            end_effector="arm_tool_link",
            package_dirs=dirs,
        ),
    )
    path, dirs = mm_dyn.example_robot_data_urdf("tiago_pro")
    mecanum = mm_dyn.Mecanum(
        "wheel_front_left_joint", "wheel_front_right_joint", "wheel_rear_left_joint", "wheel_rear_right_joint"
    )
    yield "tiago_pro", mm_dyn.load(path, mecanum, "arm_left_tool_link", package_dirs=dirs)
    path, dirs = mm_dyn.example_robot_data_urdf("tiago_dual")
    casters = [
        mm_dyn.Caster(f"caster_{s}_1_joint", f"caster_{s}_2_joint")
        for s in ("back_left", "back_right", "front_left", "front_right")
    ]
    yield (
        "tiago_dual",
        mm_dyn.load(
            path,
            mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint", casters=casters),
            "arm_left_tool_link",
            package_dirs=dirs,
            locked_joints=["suspension_*", "hand_*"],
        ),
    )


def random_state(robot, rng):
    """(q, v, τ) drawn at random and their Pinocchio counterparts (q_pin, q', τ on every coordinate)."""
    q = robot.random_configuration(rng)
    v = rng.normal(size=robot.nv)
    tau = rng.normal(size=robot.nu)
    tau_full = np.zeros(robot.n)
    tau_full[robot.input_indices] = tau
    return q, v, tau, robot.to_pinocchio(q), robot.qdot(q, v), tau_full


def per_call_us(fn, number: int, repeat: int = 5) -> float:
    """Best of ``repeat`` timings, in µs per call."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


def paired_us(baseline, ours, number: int, repeat: int = 25) -> tuple[float, float]:
    """µs per call of ``baseline`` and ``ours``, timed in alternating bursts, best burst of each.

    Alternating short bursts put both calls under the same machine conditions; the best
    burst of each is the least disturbed by other processes.
    """
    burst = max(number // repeat, 20)
    best_b = best_o = math.inf
    for _ in range(repeat):
        best_b = min(best_b, timeit.timeit(baseline, number=burst))
        best_o = min(best_o, timeit.timeit(ours, number=burst))
    return best_b / burst * 1e6, best_o / burst * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--number", type=int, default=5000, help="calls per timing")
    parser.add_argument("--forward", action="store_true", help="forward_dynamics beside pin.aba only")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    if args.forward:
        forward_only(args.number, rng)
        return
    header = (
        f"{'robot':<16}{'n':>4}{'nv':>4}{'pin.aba':>10}{'fwd_dyn':>10}{'ratio':>7}{'pin.crba':>10}"
        f"{'mass_M':>9}{'reduced':>10}{'RK4 steps/s':>13}"
    )
    print("µs per call (best burst; mm-dyn and Pinocchio alternate), same Pinocchio model and state in each row")
    print(header)
    print("-" * len(header))
    for name, robot in robots():
        model, data = robot.model, robot.model.createData()
        q, v, tau, qp, qdot, tau_full = random_state(robot, rng)
        num = args.number
        calls = {
            "aba": lambda m=model, d=data, a=qp, b=qdot, t=tau_full: pin.aba(m, d, a, b, t),
            "fd": lambda r=robot, a=q, b=v, t=tau: r.forward_dynamics(a, b, t),
            "crba": lambda m=model, d=data, a=qp: pin.crba(m, d, a),
            "M": lambda r=robot, a=q: r.mass_matrix(a),
        }
        t_aba, t_fd = paired_us(calls["aba"], calls["fd"], num)
        t_crba, t_M = paired_us(calls["crba"], calls["M"], num)
        t_red = per_call_us(lambda r=robot, a=q, b=v: r.reduced_dynamics(a, b), max(num // 5, 100))
        steps = 2000 if robot.n < 20 else 500
        traj = mm_dyn.simulate(robot.without_friction(), None, q, v, t_final=steps * 1e-4, dt=1e-4)
        rk4 = steps / traj.wall_time
        print(
            f"{name:<16}{robot.n:>4}{robot.nv:>4}{t_aba:>10.2f}{t_fd:>10.2f}{t_fd / t_aba:>7.2f}{t_crba:>10.2f}"
            f"{t_M:>9.2f}{t_red:>10.2f}{rk4:>13.0f}"
        )
    print(
        "\nratio = forward_dynamics / pin.aba on the unconstrained model (targets: planar_2dof <= 3, tiago <= 3, "
        "mecanum_5dof <= 4, tiago_dual <= 4)"
    )
    print("tiago_pro: mecanum wheels, mimic grippers; tiago_dual: suspension and hands locked, four passive casters")
    print("RK4 steps/s: plant only, zero input, 4 forward-dynamics calls per step")
    derivatives(args.number, rng)
    ground_forces_cost(args.number, rng)


def forward_only(number: int, rng) -> None:
    """The forward-dynamics columns of the first table: ``forward_dynamics`` beside ``pin.aba``, alternating."""
    header = f"{'robot':<16}{'n':>4}{'nv':>4}{'pin.aba':>10}{'fwd_dyn':>10}{'ratio':>7}"
    print("µs per call (best burst; mm-dyn and Pinocchio alternate), same Pinocchio model and state in each row")
    print(header)
    print("-" * len(header))
    for name, robot in robots():
        model, data = robot.model, robot.model.createData()
        q, v, tau, qp, qdot, tau_full = random_state(robot, rng)
        t_aba, t_fd = paired_us(
            lambda m=model, d=data, a=qp, b=qdot, t=tau_full: pin.aba(m, d, a, b, t),
            lambda r=robot, a=q, b=v, t=tau: r.forward_dynamics(a, b, t),
            number,
        )
        print(f"{name:<16}{robot.n:>4}{robot.nv:>4}{t_aba:>10.2f}{t_fd:>10.2f}{t_fd / t_aba:>7.2f}")
    print("\nratio = forward_dynamics / pin.aba on the unconstrained model (issue #26's target: <= 3)")


_aba_derivatives = pin.computeABADerivatives


def derivatives(number: int, rng) -> None:
    """Analytic derivatives of the reduced dynamics beside pin.computeABADerivatives, same model and state."""
    header = f"{'robot':<16}{'n':>4}{'nv':>4}{'pin.abaDeriv':>14}{'fwd_dyn_deriv':>15}{'ratio':>7}{'linearize':>11}"
    print("\nµs per call (best burst, alternating): derivatives of the full model, same model and state in each row")
    print(header)
    print("-" * len(header))
    for name, robot in robots():
        model, data = robot.model, robot.model.createData()
        q, v, tau, qp, qdot, tau_full = random_state(robot, rng)
        num = max(number // 5, 200)
        t_pin, t_der = paired_us(
            lambda m=model, d=data, a=qp, b=qdot, t=tau_full: _aba_derivatives(m, d, a, b, t),
            lambda r=robot, a=q, b=v, t=tau: r.forward_dynamics_derivatives(a, b, t),
            num,
        )
        t_lin = per_call_us(lambda r=robot, a=q, b=v, t=tau: r.linearize(a, b, t), num)
        print(f"{name:<16}{robot.n:>4}{robot.nv:>4}{t_pin:>14.2f}{t_der:>15.2f}{t_der / t_pin:>7.2f}{t_lin:>11.2f}")
    print(
        "\nratio = forward_dynamics_derivatives / pin.computeABADerivatives (targets: planar_2dof <= 4, tiago <= 3; "
        "caster_2dof, tiago_dual, car_2dof, swerve_2dof, pr2_base_2dof <= 4)"
    )


def ground_forces_cost(number: int, rng, names=("planar_2dof", "mecanum_5dof", "caster_2dof", "tiago")) -> None:
    """µs per call of ``ground_forces`` (forces, ZMP, utilisation) beside ``forward_dynamics``, alternating.

    Also the call with every stability measure read (support polygon, tip-over margin,
    force-angle measure), which the result computes on first access.
    """
    header = f"{'robot':<16}{'contacts':>9}{'fwd_dyn':>10}{'ground':>10}{'ratio':>7}{'+measures':>11}{'ratio':>7}"
    print("\nground_forces beside forward_dynamics, µs per call (best burst, alternating), same state")
    print(header)
    print("-" * len(header))

    def with_measures(r, a, b, t):
        g = r.ground_forces(a, b, t)
        return g.tip_over_margin, g.force_angle_measure, g.max_utilisation

    for name, robot in robots():
        if name not in names:
            continue
        q, v, tau = random_state(robot, rng)[:3]
        fd = lambda r=robot, a=q, b=v, t=tau: r.forward_dynamics(a, b, t)  # noqa: E731
        gf = lambda r=robot, a=q, b=v, t=tau: r.ground_forces(a, b, t)  # noqa: E731
        gm = lambda r=robot, a=q, b=v, t=tau: with_measures(r, a, b, t)  # noqa: E731
        t_fd, t_gf = paired_us(fd, gf, number)
        t_fd2, t_gm = paired_us(fd, gm, max(number // 5, 100))
        m = len(robot.contacts())
        print(f"{name:<16}{m:>9}{t_fd:>10.2f}{t_gf:>10.2f}{t_gf / t_fd:>7.2f}{t_gm:>11.2f}{t_gm / t_fd2:>7.2f}")
    print("ratio = ground_forces / forward_dynamics (target: planar_2dof and tiago <= 2)")


def _mpc_pair(robot, costs, q0, periods: int):
    """Median warm-started solve time [ms] of MPC without and with the stability terms, alternating call by call.

    ``costs(stab, running)`` returns a cost list. Both controllers solve from the same states (a
    closed-loop run of the plain one at the MPC period); also the share of the stability terms'
    node evaluations with an active inequality.
    """
    import time

    from mm_dyn.experiments.mpc import SETTINGS as MPC
    from mm_dyn.optimal_control import MPCController
    from mm_dyn.optimal_control.ground_costs import GroundCosts

    s = MPC["5.3"]
    h = s["horizon_s"] / s["nodes"]

    def make(stab: bool):
        return MPCController(
            robot,
            lambda: costs(stab, True),
            lambda: costs(stab, False),
            horizon=s["horizon_s"],
            nodes=s["nodes"],
            iterations=MPC["mpc"]["iterations_per_period"],
            first_iterations=MPC["mpc"]["first_solve_iterations"],
            regularization=MPC["mpc"]["regularization"],
        )

    plain, stable = make(False), make(True)
    traj = mm_dyn.simulate(robot, make(False), q0, np.zeros(robot.nv), periods * h, dt=h)
    counts = [0, 0]
    values = GroundCosts.values

    def counted(self, q, v, u):  # the share of node evaluations where a stability inequality is active
        out = values(self, q, v, u)
        counts[0] += 1
        counts[1] += any(w != 0.0 for w in out)
        return out

    times: dict[bool, list[float]] = {False: [], True: []}
    GroundCosts.values = counted
    try:
        for k in range(len(traj.t)):
            for stab, ctrl in ((False, plain), (True, stable)):
                start = time.perf_counter()
                ctrl(float(traj.t[k]), traj.q[k], traj.v[k])
                times[stab].append(time.perf_counter() - start)
    finally:
        GroundCosts.values = values
    med = {k: float(np.median(v[1:])) * 1e3 for k, v in times.items()}
    return med[False], med[True], counts[1] / max(counts[0], 1)


def stability_terms_mpc_cost(periods: int = 30) -> None:
    """Median MPC solve time with and without the stability terms, the MPC experiment's Section 5.3 settings.

    planar_2dof, horizon 1 s, 50 Euler nodes, one box-FDDP iteration per period (50 for the first
    solve), μ = 1e-4, as in ``mm-dyn reproduce mpc``: its three Section 5.3 tasks (end-effector
    path tracking; the platform task with its set-point cost), then a reach whose plain optimum
    exceeds the friction limit (the goal 0.3 m ahead of the tool), where the terms bind and the
    solver takes more line-search trials on a harder problem.
    """
    from mm_dyn.experiments import two_step as ts_exp
    from mm_dyn.experiments.mpc import SETTINGS as MPC
    from mm_dyn.experiments.mpc import _Table
    from mm_dyn.optimal_control import (
        FramePositionCost,
        FrictionCost,
        MinNormalForceCost,
        TorqueRegularization,
        VelocityRegularization,
        ZMPMarginCost,
    )

    s = MPC["5.3"]
    h = s["horizon_s"] / s["nodes"]

    def with_terms(stab: bool, running: bool, c: list) -> list:
        if running:
            c += [TorqueRegularization(s["torque_weight"]), VelocityRegularization(s["velocity_weight"])]
            if stab:
                c += [ZMPMarginCost(0.02), FrictionCost(), MinNormalForceCost(1.0)]
        return c

    print("\nMPC solve (Section 5.3 settings, planar_2dof), median of the warm-started periods, alternating [ms]")
    print(f"{'task':<22}{'without':>9}{'with':>9}{'ratio':>7}{'active':>8}")
    robot = mm_dyn.load(ts_exp.SETTINGS["robot"])
    geo = ts_exp.geometry(robot)
    robot.add_frame("set_point", "platform", (float(geo.set_point[0]), float(geo.set_point[1]), 0.0))
    t_max = periods * h + s["horizon_s"] + 1.0
    for task in ts_exp.make_tasks(robot, geo):
        ee = _Table(task.desired_ee, t_max, h)
        ref = task.controller_kwargs.get("output_reference")
        ps = None if ref is None else _Table(lambda t, ref=ref: ref.position(t)[:, :2], t_max, h)

        def costs(stab, running, ee=ee, ps=ps):
            c = [FramePositionCost(ee, s["ee_weight"], axes="xy")]
            if ps is not None:
                c.append(FramePositionCost(ps, s["set_point_weight"], frame="set_point", axes="xy"))
            return with_terms(stab, running, c)

        t0, t1, active = _mpc_pair(robot, costs, task.q0, periods)
        print(f"{task.name:<22}{t0:>9.2f}{t1:>9.2f}{t1 / t0:>7.2f}{100 * active:>7.1f}%")
    robot = mm_dyn.load("planar_2dof")
    q0 = robot.neutral()
    goal = robot.end_effector_position(q0)[:2] + np.array([0.3, 0.0])
    t0, t1, active = _mpc_pair(
        robot,
        lambda stab, running: with_terms(stab, running, [FramePositionCost(goal, s["ee_weight"], axes="xy")]),
        q0,
        periods,
    )
    print(f"{'reach 0.3 m (binding)':<22}{t0:>9.2f}{t1:>9.2f}{t1 / t0:>7.2f}{100 * active:>7.1f}%")
    print("ratio: with / without ZMP margin 2 cm, friction, min load 1 N (target <= 1.30); active: share of the")
    print("terms' node evaluations with an active inequality (the line search's trial states included)")


if __name__ == "__main__":
    import sys

    if "--derivatives" in sys.argv:  # this table alone: python benchmarks/bench_dynamics.py --derivatives
        sys.argv.remove("--derivatives")
        parser = argparse.ArgumentParser()
        parser.add_argument("--number", type=int, default=5000, help="calls per timing")
        derivatives(parser.parse_args().number, np.random.default_rng(0))
    elif "--ground" in sys.argv:  # this section alone: python benchmarks/bench_dynamics.py --ground
        sys.argv.remove("--ground")
        ground_forces_cost(5000, np.random.default_rng(0))
        stability_terms_mpc_cost()
    else:
        main()
