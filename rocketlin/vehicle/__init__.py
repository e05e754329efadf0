"""Vehicle data: load, validate, convert units and axes; the frozen data model."""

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
from .writer import vehicle_document, write_vehicle

__all__ = [
    "load_vehicle",
    "vehicle_from_dict",
    "write_vehicle",
    "vehicle_document",
    "read_mode_file",
    "to_mode_set",
    "slice_summary",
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
