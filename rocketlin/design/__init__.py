"""rocketlin.design: preliminary TVC design, filters, gain schedules and convex multi-slice design.

Typical use::

    >>> from rocketlin.design import design_vehicle, DesignOptions, write_design
    >>> design = design_vehicle(vehicle, options=DesignOptions(method="pd"))
    >>> design.summary()   # gains, margins per slice and mid-point, binding criteria
    >>> write_design("vehicle.toml", design.vehicle, "designed.toml")

Building blocks: rigid placement and closed-form margins (:mod:`.rigid`), drift-minimum and
load-relief laws (:mod:`.variants`), the loop split into sensor channels (:mod:`.channels`) with
fast candidate evaluation (:mod:`.law`, :mod:`.surrogate`; on the exact sampled loop at
z = e^(jωT), :mod:`.sampled`), numerical refinement (:mod:`.refine`),
filter design helpers (:mod:`.filter_design`), mid-interval plants (:mod:`.midpoints`), schedules
and the smoothing QP (:mod:`.schedule`), convex multi-slice design (:mod:`.convex`) and engine
verification (:mod:`.verify`). Every design returned is verified by the margins engine.
"""

from .channels import CHANNELS, LoopChannels, loop_channels
from .convex import ConvexOptions, convex_refine, disk_exclusion
from .filter_design import (
    FilterDesign,
    FilterSliceEffect,
    coupled_frequency,
    design_lead_lag,
    design_lowpass,
    design_notch,
)
from .law import (
    DesignLaw,
    filter_response,
    loop_response,
    loop_state_space,
    path_responses,
    with_drift,
)
from .midpoints import Midpoint, floor_steps, interpolate_slice, midpoints, same_configuration
from .refine import DesignPoint, RefineResult, initial_gains, placement_slacks, refine
from .rigid import (
    RigidMargins,
    RigidPlant,
    place_pd,
    place_pid,
    placement_of,
    rigid_loop,
    rigid_margins,
    rigid_plant,
)
from .sampled import filter_on, prototype_channels, prototype_filters, warped_frequency
from .schedule import (
    build_schedule,
    configuration_breaks,
    controller_table,
    smooth_schedule,
    with_schedule,
    write_design,
)
from .smoothing import smooth_design
from .starts import auto_filters, global_filters, placement_candidates
from .summary import design_summary, filter_text
from .surrogate import GridMargins, GridVerdict, grid_margins, slack_scale
from .tuning import FilterParameters, GainStructure
from .variants import (
    DriftMinimum,
    LoadRelief,
    SteadyWind,
    drift_minimum_ka,
    load_relief_ka,
    steady_wind_response,
)
from .vehicle_design import DesignOptions, DesignTargets, SliceDesign, VehicleDesign, design_vehicle
from .verify import PointCheck, check_design, check_point

__all__ = [
    # rigid design
    "RigidPlant",
    "RigidMargins",
    "rigid_plant",
    "place_pd",
    "place_pid",
    "placement_of",
    "rigid_margins",
    "rigid_loop",
    # variants
    "SteadyWind",
    "steady_wind_response",
    "drift_minimum_ka",
    "load_relief_ka",
    "DriftMinimum",
    "LoadRelief",
    # loops and candidate laws
    "CHANNELS",
    "LoopChannels",
    "loop_channels",
    "DesignLaw",
    "filter_response",
    "path_responses",
    "loop_response",
    "loop_state_space",
    "with_drift",
    "warped_frequency",
    "prototype_filters",
    "prototype_channels",
    "filter_on",
    "GridMargins",
    "GridVerdict",
    "grid_margins",
    "slack_scale",
    # refinement
    "FilterParameters",
    "GainStructure",
    "DesignPoint",
    "RefineResult",
    "refine",
    "initial_gains",
    "placement_slacks",
    # filters
    "FilterDesign",
    "FilterSliceEffect",
    "design_lowpass",
    "design_notch",
    "design_lead_lag",
    "coupled_frequency",
    # schedules
    "Midpoint",
    "interpolate_slice",
    "midpoints",
    "floor_steps",
    "same_configuration",
    "build_schedule",
    "with_schedule",
    "smooth_schedule",
    "configuration_breaks",
    "controller_table",
    "write_design",
    # convex
    "ConvexOptions",
    "convex_refine",
    "disk_exclusion",
    # whole vehicle
    "DesignTargets",
    "DesignOptions",
    "SliceDesign",
    "VehicleDesign",
    "design_vehicle",
    "auto_filters",
    "global_filters",
    "placement_candidates",
    "smooth_design",
    "PointCheck",
    "check_point",
    "check_design",
    "design_summary",
    "filter_text",
]
