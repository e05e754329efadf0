"""rocketlin.plot: matplotlib charts of open loops and margin results.

Every function takes ``ax=`` (a new figure when omitted; no pyplot state is touched) and the
result objects it draws, and returns a dict of the artists it made. matplotlib is imported only
when a chart is drawn. Typical use::

    from rocketlin.plot import frequency_response, bode_plot, nichols_plot

    resp = frequency_response(loop, modes=loop_modes)     # loop: rocketlin.loops.TVCLoop
    bode_plot(resp, report)                               # report: MarginReport
    nichols_plot([resp_a, resp_b], [rep_a, rep_b], criteria=vehicle.criteria, ax=ax)
"""

from .bode import bode_plot
from .history import GAIN_UNITS, gain_schedule_plot, margin_history_plot
from .nichols import exclusion_zone, nichols_offset, nichols_plot, nichols_window
from .nyquist import compress_radius, nyquist_plot, pole_map_plot
from .phase import (
    WrappedPhase,
    anchor_frequency,
    anchor_phase,
    choose_phase_offset,
    choose_phase_window,
    wrap_phase,
)
from .quantities import MARGIN_QUANTITIES, MarginQuantity, quantity, worst_mode_verdict
from .response import FrequencyResponse, frequency_response
from .singular_values import multiloop_history_plot, singular_value_plot

__all__ = [
    "FrequencyResponse",
    "frequency_response",
    "bode_plot",
    "nichols_plot",
    "nichols_offset",
    "nichols_window",
    "exclusion_zone",
    "nyquist_plot",
    "pole_map_plot",
    "compress_radius",
    "margin_history_plot",
    "gain_schedule_plot",
    "GAIN_UNITS",
    "WrappedPhase",
    "anchor_frequency",
    "anchor_phase",
    "choose_phase_offset",
    "choose_phase_window",
    "wrap_phase",
    "MarginQuantity",
    "MARGIN_QUANTITIES",
    "quantity",
    "worst_mode_verdict",
    "singular_value_plot",
    "multiloop_history_plot",
]
