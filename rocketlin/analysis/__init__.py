"""rocketlin.analysis: exact frequency responses, all crossings, certified stability and margins.

Pure computation on SISO open loops L broken at the actuator command (closed loop 1 + L = 0),
with an optional exact delay, continuous or discrete. Loops may be rocketlin LinearSystems,
python-control systems or (A, B, C, D) arrays.

Typical use::

    from rocketlin.analysis import prepare_loop, stability_margins, LoopModes, LoopMode

    report = stability_margins(loop, delay=0.02, modes=LoopModes((LoopMode("bend1", "bending",
                               18.0, 0.005),)), criteria=vehicle.criteria)
    report.stable, report.crossings.all, report.classified, report.verdicts

Multi-loop robustness: :func:`multiloop_disk_margin` (simultaneous disk margins of a square
MIMO loop, with the loop-at-a-time ones beside them), :func:`singular_value_data`
(σ(I + L), σ(I + L⁻¹)), :func:`three_axis_margins` (a vehicle's coupled pitch/yaw/roll loops
at a slice) and :func:`worst_case` over a :class:`ParameterBox` of parameter intervals.
"""

from .certificate import StabilityCertificate, nyquist_certificate
from .classify import (
    ClassifiedMargins,
    CriterionVerdict,
    LoopMode,
    LoopModes,
    ModeMargin,
    classify_margins,
    evaluate_criteria,
)
from .crossings import Crossing, Crossings, find_crossings, wrap_phase_deg
from .disk import DiskMargin, disk_from_alpha, disk_margin
from .flight import FlightGap, FlightMargins, FlightPoint, WorstMargin, flight_margins
from .grid import DEFAULT_CLUSTER_OFFSETS, frequency_grid
from .margins import MarginReport, delay_margin, stability_margins
from .mimo import (
    MultiloopDiskMargin,
    SingularValueData,
    mu_bounds,
    multiloop_disk_margin,
    singular_value_data,
)
from .multiloop import ThreeAxisMargins, three_axis_margins, vehicle_three_axis_margins
from .response import PreparedLoop, prepare_loop
from .vehicle import SliceMargins, loop_modes, slice_margins, vehicle_margins
from .worst_case import BoxWorstCase, ParameterBox, worst_case

__all__ = [
    "PreparedLoop",
    "prepare_loop",
    "frequency_grid",
    "DEFAULT_CLUSTER_OFFSETS",
    "Crossing",
    "Crossings",
    "find_crossings",
    "wrap_phase_deg",
    "StabilityCertificate",
    "nyquist_certificate",
    "DiskMargin",
    "disk_margin",
    "disk_from_alpha",
    "LoopMode",
    "LoopModes",
    "ModeMargin",
    "ClassifiedMargins",
    "CriterionVerdict",
    "classify_margins",
    "evaluate_criteria",
    "MarginReport",
    "stability_margins",
    "delay_margin",
    "SliceMargins",
    "loop_modes",
    "slice_margins",
    "vehicle_margins",
    "FlightMargins",
    "FlightPoint",
    "FlightGap",
    "WorstMargin",
    "flight_margins",
    "MultiloopDiskMargin",
    "SingularValueData",
    "multiloop_disk_margin",
    "singular_value_data",
    "mu_bounds",
    "ThreeAxisMargins",
    "three_axis_margins",
    "vehicle_three_axis_margins",
    "ParameterBox",
    "BoxWorstCase",
    "worst_case",
]
