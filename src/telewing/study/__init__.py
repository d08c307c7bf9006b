"""The study: morph states x altitude x angle-of-attack flutter sweeps with caching, resume and
parallel execution (docs/method.md §1-8).

Typical use (a notebook)::

    from telewing.config import Config, load_config
    from telewing.study import run_study, write_outputs

    config = Config()                         # the built-in default case (coarse mesh)
    result = run_study(config, "run", workers=2)
    write_outputs(result)                     # summary.json, flutter.csv, PNG, VTU, report.md

The stages are importable one by one from :mod:`telewing.study.stages` and
:mod:`telewing.study.flutter_stage`.
"""

from ..flutter.wing import wing_modal_basis
from .flutter_stage import FlutterPointResult, exposed_planform, flutter_point
from .outputs import write_outputs
from .runner import StudyResult, run_study, study_executor
from .stages import (
    IdentificationStageResult,
    ReferenceResult,
    StateResult,
    identification_stage,
    mesh_stage,
    reference_stage,
    state_stage,
)

__all__ = [
    "wing_modal_basis",
    "FlutterPointResult",
    "IdentificationStageResult",
    "ReferenceResult",
    "StateResult",
    "StudyResult",
    "exposed_planform",
    "flutter_point",
    "identification_stage",
    "mesh_stage",
    "reference_stage",
    "run_study",
    "state_stage",
    "study_executor",
    "write_outputs",
]
