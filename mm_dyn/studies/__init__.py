"""Robustness studies: Monte-Carlo sweeps of closed-loop runs over parameters and conditions, on Dask.

A study (:class:`StudySpec`, plain data or a TOML file) names a plant, the controllers'
model, controllers with their settings, references, a horizon and a sampler of
conditions (:mod:`mm_dyn.studies.conditions`). :func:`run_study` runs it serially, on a
local Dask cluster or on an existing one (:mod:`mm_dyn.studies.execution`), one record
of metrics per run (:mod:`mm_dyn.studies.runner`), saved as Parquet and CSV beside the
description (:mod:`mm_dyn.studies.records`) so that it can be extended and resumed;
:func:`write_report` draws the distributions and lists the worst cases.

Needs the ``studies`` extra: ``pip install 'mm-dyn[studies]'`` (dask[distributed], pandas, pyarrow).
"""

from .conditions import CONDITION_KINDS, SCALE_PARAMETERS, Condition, apply_conditions, body_names
from .errors import MissingDependencyError, StudyMismatchError, StudySpecError
from .execution import dask_client, execute
from .records import RecordStore, to_frame
from .report import ecdf, worst_cases, write_report
from .runner import draw_conditions, run_one
from .samplers import Normal, Uniform, run_rng
from .spec import CONTROLLERS, REFERENCES, ControllerSpec, RobotSpec, StudySpec
from .study import StudyResult, run_study, study_tasks

__all__ = [
    "CONDITION_KINDS",
    "CONTROLLERS",
    "REFERENCES",
    "SCALE_PARAMETERS",
    "Condition",
    "ControllerSpec",
    "MissingDependencyError",
    "Normal",
    "RecordStore",
    "RobotSpec",
    "StudyMismatchError",
    "StudyResult",
    "StudySpec",
    "StudySpecError",
    "Uniform",
    "apply_conditions",
    "body_names",
    "dask_client",
    "draw_conditions",
    "ecdf",
    "execute",
    "run_one",
    "run_rng",
    "run_study",
    "study_tasks",
    "to_frame",
    "worst_cases",
    "write_report",
]
