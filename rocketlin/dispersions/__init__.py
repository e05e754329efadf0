"""rocketlin.dispersions: dispersed parameters, Monte Carlo and corner cases, batch runs on
local processes or a Dask cluster.

Typical use::

    from rocketlin.dispersions import load_vehicle_with_dispersions, run_dispersions

    vehicle, spec = load_vehicle_with_dispersions("vehicles/heavy_launcher.toml")
    results = run_dispersions(vehicle, spec, cases=1000, slices="max-q", out="runs/hl")
    stats = results.get("max-q", "pitch").statistics()
    # between the delivered slices: the one interpolation rule's slice, then dispersed
    between = run_dispersions(vehicle, spec, cases=200, times=[55.0], out="runs/hl-55s")

Specification schema: :mod:`rocketlin.dispersions.spec`; sampling:
:mod:`rocketlin.dispersions.sampling`; what a case computes:
:mod:`rocketlin.dispersions.engine`; statistics: :mod:`rocketlin.dispersions.results`.
"""

from ._errors import DispersionRunError, DispersionSpecError, DispersionStoreError
from .apply import CaseBuilder, Column, case_columns, dispersed_case
from .box import (
    SliceWorstCase,
    check_metric_name,
    dispersion_box,
    margin_metric,
    slice_worst_case,
)
from .design_cases import design_cases
from .distributions import Discrete, Normal, TruncatedNormal, Uniform
from .engine import BatchResult, NicholsGrid, SliceTask, evaluate_cases
from .executors import DaskExecutor, Executor, ProcessExecutor, SerialExecutor, available_cores
from .results import (
    DEFAULT_PERCENTILES,
    DispersionResults,
    MarginStatistics,
    NicholsCloud,
    SliceDispersion,
    WorstCase,
)
from .run import (
    dispersion_slices,
    load_results,
    load_worst_cases,
    resolve_slices,
    run_dispersions,
    save_worst_cases,
)
from .sampling import CaseDesign, case_design
from .spec import (
    DispersionSpec,
    Parameter,
    find_dispersion_spec,
    load_dispersion_spec,
    load_vehicle_with_dispersions,
    spec_from_dict,
)
from .targets import TARGETS, Target

__all__ = [
    "DispersionSpecError",
    "DispersionStoreError",
    "DispersionRunError",
    "Uniform",
    "Normal",
    "TruncatedNormal",
    "Discrete",
    "Target",
    "TARGETS",
    "Parameter",
    "DispersionSpec",
    "spec_from_dict",
    "load_dispersion_spec",
    "load_vehicle_with_dispersions",
    "find_dispersion_spec",
    "Column",
    "CaseBuilder",
    "case_columns",
    "dispersion_box",
    "margin_metric",
    "slice_worst_case",
    "check_metric_name",
    "SliceWorstCase",
    "dispersed_case",
    "design_cases",
    "CaseDesign",
    "case_design",
    "NicholsGrid",
    "SliceTask",
    "BatchResult",
    "evaluate_cases",
    "Executor",
    "SerialExecutor",
    "ProcessExecutor",
    "DaskExecutor",
    "available_cores",
    "run_dispersions",
    "load_results",
    "load_worst_cases",
    "save_worst_cases",
    "resolve_slices",
    "dispersion_slices",
    "DEFAULT_PERCENTILES",
    "WorstCase",
    "MarginStatistics",
    "NicholsCloud",
    "SliceDispersion",
    "DispersionResults",
]
