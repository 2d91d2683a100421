"""Shared fixtures: the bundled robots, TIAGo from example-robot-data and a composed robot."""

from __future__ import annotations

import contextlib
import functools
import os
import signal

# pytest-xdist fills the cores with one process each: a BLAS thread pool on top of that only
# oversubscribes them (read by OpenBLAS when numpy is first imported, so before that import).
# The names are mm_dyn.experiments.runner.BLAS_THREAD_VARIABLES, written out because importing
# mm_dyn imports numpy; test_cli checks that the two lists agree.
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
for _var in BLAS_THREAD_VARIABLES:
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402
from hypothesis.database import DirectoryBasedExampleDatabase  # noqa: E402

import mm_dyn  # noqa: E402

# Property tests over generated robots (tests/test_generated_robots.py). "mm_dyn" is the default
# profile: a bounded number of robots per test (each test sets its own max_examples within this
# budget, hypothesis_examples below), no deadline (the first robot of a test pays for imports).
# "thorough" (pytest --hypothesis-profile thorough) draws 25 times as many. Failures are stored in .hypothesis/ at
# the repository root and replayed first on the next run; the falsifying seed in the report
# rebuilds the robot with mm_dyn.testing.random_robot(seed).
_HYPOTHESIS_DB = DirectoryBasedExampleDatabase(os.path.join(os.path.dirname(__file__), "..", ".hypothesis", "examples"))
_HYPOTHESIS_COMMON = {
    "deadline": None,
    "database": _HYPOTHESIS_DB,
    "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large],
}
settings.register_profile("mm_dyn", max_examples=20, **_HYPOTHESIS_COMMON)
settings.register_profile("thorough", max_examples=500, **_HYPOTHESIS_COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "mm_dyn"))


def hypothesis_examples(n: int) -> int:
    """A property test's example count: ``n`` by default, 25 n under ``--hypothesis-profile thorough``.

    Called when a test module is imported (collection), after pytest has loaded the profile.
    """
    return 25 * n if settings.get_current_profile_name() == "thorough" else n


ROBOT_NAMES = ("planar_2dof", "omni_3dof", "omni_3dof_real", "omni_platform", "free_base", "tiago", "omni_ur5")


@contextlib.contextmanager
def default_sigint():
    """Start subprocesses in this block with Ctrl-C at its default, whatever this process inherited.

    A command started in the background of a non-interactive shell (``pytest ... &``, some CI
    runners) ignores SIGINT, Python keeps it ignored, and a child inherits that: a test that stops
    a command with SIGINT would wait for nothing. A Python handler is reset to the default in the
    child, so setting one here gives the child the disposition a terminal's foreground job has.
    """
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@functools.cache
def make_robot(name: str, friction: bool = True) -> mm_dyn.MobileManipulator:
    """Build one of the test robots (cached: loading TIAGo takes a while)."""
    if name == "tiago":
        path, dirs = mm_dyn.example_robot_data_urdf("tiago")
        return mm_dyn.load(
            path,
            platform=mm_dyn.DifferentialDrive(left_wheel="wheel_left_joint", right_wheel="wheel_right_joint"),
            end_effector="arm_tool_link",
            package_dirs=dirs,
            friction=friction,
        )
    if name == "omni_ur5":
        path, dirs = mm_dyn.example_robot_data_urdf("ur5")
        return mm_dyn.compose(
            "omni_platform",
            path,
            mm_dyn.Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"]),
            "tool0",
            mount_frame="arm_mount",
            package_dirs=dirs,
            friction=friction,
        )
    if name == "free_base":
        # the omni_3dof tree on a free planar base (no wheel constraint; base forces are inputs)
        return mm_dyn.load(
            mm_dyn.urdf_directory() / "omni_3dof.urdf",
            platform=mm_dyn.Omnidirectional([]),
            end_effector="tool",
            friction=friction,
        )
    return mm_dyn.load(name, friction=friction)


@pytest.fixture(params=ROBOT_NAMES)
def robot(request) -> mm_dyn.MobileManipulator:
    return make_robot(request.param)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


def random_state(robot, rng, speed: float = 1.0):
    """A random (q, v, tau) for a robot."""
    q = robot.random_configuration(rng)
    v = speed * rng.normal(size=robot.nv)
    tau = rng.normal(size=robot.nu)
    return q, v, tau


#: Long planning tests (the Section 5.1 reproduction 30-65 s, the others 3-25 s), started first so that
#: pytest-xdist's workers do not end with one of them running alone after the rest of the suite. The
#: first two are in the slow selection (`-m slow`), where the order counts as much.
LONGEST_FIRST = (
    "test_planning.py::test_section_5_1_reproduction_both_searches_within_two_percent_of_direct_transcription",
    "test_planning.py::test_powell_beats_the_initial_solution_and_matches_direct_transcription",
    "test_planning.py::test_runs_unchanged_on_tiago",
)


#: Tests that mostly wait (headless Chromium drawing a page, a stand-in browser stopped at its time
#: limit): 6-9 s and 2-3 s each with a core idle. Started after the long ones rather than last (their
#: place in collection order), where the other worker may have finished and both cores would idle.
WAITING_EARLY = (
    "test_viz.py::test_exported_animation_is_drawn_by_chromium",
    "test_viz.py::test_screenshot_kills_a_hung_browser_and_tries_again",
)


def pytest_collection_modifyitems(config, items):
    early = LONGEST_FIRST + WAITING_EARLY

    def rank(item) -> int:
        function = item.nodeid.split("[", 1)[0]  # parametrized tests: every parameter set
        for k, name in enumerate(early):
            if function.endswith(name):
                return k
        return len(early)

    items.sort(key=rank)  # stable: the others keep their order
