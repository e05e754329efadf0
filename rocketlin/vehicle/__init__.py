"""Vehicle data: load, validate, convert units and axes; the frozen data model."""

from .interpolation import (
    SliceInterpolator,
    event_slices,
    flight_events,
    grid_slices,
    slice_interpolator,
)
from .loader import load_vehicle, vehicle_from_dict
from .modefiles import read_mode_file, to_mode_set
from .model import (
    DOF_NAMES,
    ActuatorSpec,
    Aero,
    AxisGains,
    ControllerSpec,
    Criteria,
    Engine,
    FEMBody,
    FilterSpec,
    GainSchedule,
    MassProperties,
    ModeSet,
    Sensor,
    SloshState,
    SloshTank,
    Station,
    TimeSlice,
    Vehicle,
)
from .summary import SliceSummary, slice_summary
from .tracking import ModeDelivery, ModeTrackingWarning, ModeTracks, mac_matrix, track_modes
from .writer import vehicle_document, write_vehicle

__all__ = [
    "load_vehicle",
    "vehicle_from_dict",
    "write_vehicle",
    "vehicle_document",
    "read_mode_file",
    "to_mode_set",
    "slice_summary",
    "slice_interpolator",
    "SliceInterpolator",
    "flight_events",
    "event_slices",
    "grid_slices",
    "track_modes",
    "ModeDelivery",
    "ModeTracks",
    "ModeTrackingWarning",
    "mac_matrix",
    "SliceSummary",
    "DOF_NAMES",
    "ActuatorSpec",
    "Aero",
    "AxisGains",
    "ControllerSpec",
    "Criteria",
    "Engine",
    "FEMBody",
    "FilterSpec",
    "GainSchedule",
    "MassProperties",
    "ModeSet",
    "Sensor",
    "SloshState",
    "SloshTank",
    "Station",
    "TimeSlice",
    "Vehicle",
]
