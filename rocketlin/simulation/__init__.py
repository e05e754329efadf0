"""rocketlin.simulation: time-domain verification of the scheduled TVC loop.

- :func:`simulate`: linear time-varying simulation over a flight-time window — plant, gains and
  filters interpolated in time between slices (:mod:`rocketlin.vehicle.interpolation`), wind
  profile with shear and 1-cosine gusts, actuator rate and position limits as nonlinearities;
- :func:`injection_margins`: gain and delay margins at a frozen slice by injection in the time
  domain, compared with the frequency-domain margins of the same loop;
- :func:`beam_delivery`: mass-weighted FEM deliveries from the beam model for mode tracking.

Figures and the report section are in :mod:`rocketlin.report.simulation` (matplotlib is never
imported here).
"""

from .actuator import LimitedActuator
from .fem import beam_delivery, beam_mass_weight
from .injection import (
    InjectionMargins,
    InjectionOptions,
    InjectionWarning,
    MarginBracket,
    injection_margins,
)
from .loop_model import LoopModel, loop_model
from .scheduled import ScheduledLoop, scheduled_loop
from .simulate import SimulationOptions, SimulationResult, simulate
from .wind import Gust, WindProfile, load_wind

__all__ = [
    "simulate",
    "SimulationOptions",
    "SimulationResult",
    "injection_margins",
    "InjectionOptions",
    "InjectionMargins",
    "MarginBracket",
    "InjectionWarning",
    "loop_model",
    "LoopModel",
    "scheduled_loop",
    "ScheduledLoop",
    "LimitedActuator",
    "WindProfile",
    "Gust",
    "load_wind",
    "beam_delivery",
    "beam_mass_weight",
]
