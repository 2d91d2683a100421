"""Accuracy figures of the new wheeled robots against independent references.

For each robot (the bundled mecanum and caster robots, tiago_pro, tiago_dual,
TIAGo with its hand locked, z1 and Panda on the omni platform) prints: the
forward dynamics against the KKT form with contact rows written from the wheel
geometry (worst relative error over 100 random states), |A_ref F|, F'v against a
central difference, the energy drift of a 10 s unforced frictionless RK4 run at
1 ms (relative to the largest kinetic energy of the run) and the largest contact
slip along it. The test suite asserts the same quantities (tests/test_wheels.py).

Run from the repository root: ``python benchmarks/wheel_checks.py [--seconds 10]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import mm_dyn  # noqa: E402
from tests.test_wheels import ROBOTS, build  # noqa: E402
from tests.wheel_truth import ContactGeometry, kkt_qddot  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="length of the energy run [s]")
    parser.add_argument("--states", type=int, default=100, help="random states of the KKT check")
    args = parser.parse_args()
    print(f"{'robot':<18}{'n':>4}{'nv':>4}{'KKT rel':>10}{'|A_ref F|':>11}{'Fdot v':>10}{'energy':>10}{'slip m/s':>10}")
    for name in ROBOTS:
        robot = build(name)
        rng = np.random.default_rng(1)
        geometry = ContactGeometry(robot)
        kkt = af = fd = 0.0
        for _ in range(args.states):
            q = robot.random_configuration(rng)
            v = rng.normal(size=robot.nv)
            tau = rng.normal(size=robot.nu)
            qdd = robot.F(q) @ robot.forward_dynamics(q, v, tau) + robot.F_dot(q, v) @ v
            ref = kkt_qddot(robot, geometry, q, v, tau)
            kkt = max(kkt, np.abs(qdd - ref).max() / max(1.0, np.abs(ref).max()))
            F = robot.F(q)
            af = max(af, np.abs(geometry.rows(q, F @ v)[0] @ F).max())
            qdot, eps = F @ v, 1e-6
            d = (robot.F(q + eps * qdot) - robot.F(q - eps * qdot)) / (2 * eps) @ v
            fd = max(fd, np.abs(robot.F_dot(q, v) @ v - d).max() / max(1.0, np.abs(d).max()))
        plant = robot.without_friction()
        rng = np.random.default_rng(4)
        q0 = plant.random_configuration(rng)
        traj = mm_dyn.simulate(plant, None, q0, 0.3 * rng.normal(size=plant.nv), args.seconds, 1e-3)
        energy = traj.energy()
        ke = max(plant.kinetic_energy(q, qd) for q, qd in zip(traj.q[::50], traj.qdot[::50], strict=True))
        slip = max(
            np.abs(geometry.rows(q, qd)[0] @ qd).max() for q, qd in zip(traj.q[::20], traj.qdot[::20], strict=True)
        )
        drift = np.abs(energy - energy[0]).max() / ke
        print(f"{name:<18}{robot.n:>4}{robot.nv:>4}{kkt:>10.1e}{af:>11.1e}{fd:>10.1e}{drift:>10.1e}{slip:>10.1e}")
    print(f"energy: max |E - E0| / max KE over {args.seconds:g} s; slip: max |A_ref(q) q'| at every 20th sample")


if __name__ == "__main__":
    t0 = time.time()
    main()
    print(f"({time.time() - t0:.0f} s)")
