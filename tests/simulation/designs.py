"""A loop known to be stable for the simulation tests: the quickstart, rigid + slosh, placed gains.

The example vehicles' controllers are preliminary; here every slice gets the rigid-body PD
placement of docs/theory/design.md, K_P = (ω_c² + μ_α)/μ_c, K_D = 2ζω_c/μ_c with ω_c = 2.5 rad/s and
ζ = 0.7, scheduled linearly in time, a 40 rad/s (ζ 0.7) command low-pass as the only filter
(independent of whatever controller the committed vehicle file carries), and the bending modes
are truncated (n_modes = 0).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from rocketlin.loops import LoopOptions
from rocketlin.plant import PlantOptions
from rocketlin.vehicle import FilterSpec, GainSchedule, load_vehicle, slice_summary

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"
RIGID = LoopOptions(plant=PlantOptions(n_modes=0))


def placed_gains(vehicle, *, omega_c: float = 2.5, zeta: float = 0.7, scale: float = 1.0):
    """(kp, kd) lists per slice from the rigid-body placement, kp multiplied by ``scale``."""
    kp, kd = [], []
    for s in vehicle.slices:
        sm = slice_summary(vehicle, s)
        kp.append(scale * (omega_c**2 + sm.mu_alpha) / sm.mu_c)
        kd.append(2 * zeta * omega_c / sm.mu_c)
    return kp, kd


def scheduled_quickstart(*, scale: float = 1.0, **kw):
    """The quickstart with the placed gains as its pitch and yaw schedule."""
    v = load_vehicle(QUICKSTART)
    kp, kd = placed_gains(v, scale=scale, **kw)
    table = {"kp": kp, "kd": kd}
    sched = GainSchedule(times=v.times, gains={"pitch": table, "yaw": table})
    lowpass = FilterSpec(kind="lowpass2", params={"omega": 40.0, "zeta": 0.7}, path="command")
    return replace(v, controller=replace(v.controller, schedule=sched, filters=(lowpass,)))
