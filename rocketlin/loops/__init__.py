"""rocketlin.loops: assemble blocks by signal name, break loops, closed-loop systems.

:func:`connect` / :func:`closed_loop` wire blocks into one state space; :func:`break_loop` and
:func:`loop_at_a_time` return the open loop L (1 + L = 0) at named points, with exact delays;
:func:`tvc_loop` assembles a vehicle's standard TVC loop at a slice from its specs.
"""

from .breaking import OpenLoop, break_loop, default_break_points, loop_at_a_time
from .connect import closed_loop, connect
from .tvc import LoopOptions, TVCLoop, sampling_model, tvc_loop

__all__ = [
    "connect",
    "closed_loop",
    "break_loop",
    "loop_at_a_time",
    "default_break_points",
    "OpenLoop",
    "tvc_loop",
    "TVCLoop",
    "LoopOptions",
    "sampling_model",
]
