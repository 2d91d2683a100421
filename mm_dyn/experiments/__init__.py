"""The paper's Section 5 experiments, each a module with ``run(out_dir, *, html=False, quick=False) -> dict``.

Each ``run`` writes ``out_dir/metrics.json`` and PNG figures, prints a table and
returns the metrics. ``quick=True`` shortens durations for tests.
"""

from __future__ import annotations

import importlib

#: Experiment name (as on the command line) -> module implementing it.
EXPERIMENTS: dict[str, str] = {
    "mpc": "mm_dyn.experiments.mpc",
    "planning": "mm_dyn.experiments.planning",
    "robustness": "mm_dyn.experiments.robustness",
    "sliding-mode": "mm_dyn.experiments.sliding_mode",
    "stability": "mm_dyn.experiments.stability",
    "two-step": "mm_dyn.experiments.two_step",
}

#: Experiments that ``mm-dyn reproduce all`` leaves out (too long for it; run them by name).
NOT_IN_ALL: tuple[str, ...] = ("robustness",)


def get(name: str):
    """The module of an experiment by its command-line name."""
    from ..exceptions import InvalidArgumentError  # noqa: PLC0415

    if name not in EXPERIMENTS:
        raise InvalidArgumentError("experiment", name, f"one of {sorted(EXPERIMENTS)}")
    return importlib.import_module(EXPERIMENTS[name])


def available() -> list[str]:
    """Names of the experiments whose module is installed."""
    out = []
    for name, mod in EXPERIMENTS.items():
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError:
            continue
        out.append(name)
    return out
