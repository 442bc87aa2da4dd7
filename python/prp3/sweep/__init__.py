"""Monte Carlo robustness sweeps: thousands of perturbed scenarios, every controller on
the same perturbation (a paired comparison), on all cores or on any executor, with the
same bits either way.

Quick start::

    from prp3 import sweep
    study = sweep.Study("servo", ("pi", "fuzzy-pi"))
    result = sweep.run(study, [sweep.parse_spread("plant.gain=20%")], samples=1000, seed=1)
    print(result.summary())

Reproducibility: sample i draws from ChaCha20 keyed by the seed on stream i (see
``rust/src/sweep/stream.rs``); the result is identical for any thread count, chunk size
or executor, and is stored with the seed and the prp3 version.
"""

from __future__ import annotations

from .checkpoint import CheckpointError
from .dask import SchedulerError, dask_executor
from .defaults import DEFAULT_CONTROLLERS, default_spreads, default_study
from .execute import SweepInterrupted, run
from .result import Failure, PairedStats, Summary, SweepResult, read_csv
from .spec import (
    FAMILIES,
    MODES,
    Parameter,
    Perturbation,
    Study,
    choice,
    load_scenario,
    lognormal,
    normal,
    parse_spread,
    truncnormal,
    uniform,
)

__all__ = [
    "DEFAULT_CONTROLLERS",
    "FAMILIES",
    "MODES",
    "CheckpointError",
    "Failure",
    "PairedStats",
    "Parameter",
    "Perturbation",
    "SchedulerError",
    "Study",
    "Summary",
    "SweepInterrupted",
    "SweepResult",
    "choice",
    "dask_executor",
    "default_spreads",
    "default_study",
    "load_scenario",
    "lognormal",
    "normal",
    "parse_spread",
    "read_csv",
    "run",
    "truncnormal",
    "uniform",
]
