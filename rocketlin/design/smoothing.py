"""Smoothing a designed schedule by a QP, re-verified by the margins engine."""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Literal

import numpy as np

from ..errors import ModelError
from ..vehicle.model import AxisGains, GainSchedule
from .schedule import configuration_breaks, smooth_schedule, with_schedule
from .verify import check_design

if TYPE_CHECKING:
    from .vehicle_design import VehicleDesign

__all__ = ["smooth_design"]

_HELD = ("kv", "kpos", "kvel")
"""Drift gains the design holds as the vehicle flies them (:mod:`.channels`): not smoothed."""


def smooth_design(
    design: VehicleDesign,
    *,
    smoothness: float = 1.0,
    band: float = 0.1,
    monotone: Literal["increasing", "decreasing"] | None = None,
    rounds: int = 4,
) -> VehicleDesign:
    """Smooth a design's schedule by the QP of :func:`~rocketlin.design.schedule.smooth_schedule`
    and re-verify it with the margins engine.

    Each gain may move within ±``band`` (relative) of its designed value; where the engine
    finds a point failing, the band of the slices next to it is halved (and dropped to 0 below
    0.1 %) and the QP solved again, up to ``rounds`` times. Gains that are zero somewhere are
    left as designed; jumps at configuration changes are not smoothed.

    Parameters
    ----------
    design : VehicleDesign
        The design to smooth.
    smoothness : float
        Weight of the second-difference penalty of the QP (dimensionless factor).
    band : float
        Relative band each gain may move within (fraction of its designed value).
    monotone : {'increasing', 'decreasing'} or None
        Constrain each gain's schedule to be monotone.
    rounds : int
        Re-verification rounds.

    Returns
    -------
    VehicleDesign
        The smoothed, re-verified design.
    """
    if not 0.0 <= band < 1.0:
        raise ModelError(f"smooth_design: band must be in [0, 1); got {band!r}")
    opt = design.options
    base = design.vehicle
    sched = design.schedule
    times = np.asarray(sched.times)
    n = times.size
    breaks = configuration_breaks(base)
    bands = {axis: np.full(n, float(band)) for axis in sched.gains}
    index = {s.name: k for k, s in enumerate(base.slices)}
    checks = design.checks
    vehicle = base
    new_sched = sched
    for _ in range(max(1, rounds)):
        gains = {}
        for axis, row in sched.gains.items():
            out = {}
            for name, values in row.items():
                g = np.asarray(values, dtype=float)
                if np.any(g == 0.0) or n < 3 or name in _HELD:  # drift gains: held, as flown
                    out[name] = g
                    continue
                b = bands[axis]
                lo, hi = np.minimum(g * (1 - b), g * (1 + b)), np.maximum(g * (1 - b), g * (1 + b))
                out[name] = smooth_schedule(
                    times, g, lo, hi, breaks=breaks, smoothness=smoothness, monotone=monotone
                )
            gains[axis] = out
        new_sched = GainSchedule(times=times, gains=gains, interpolation=sched.interpolation)
        vehicle = with_schedule(base, new_sched, design.filters)
        checks = check_design(
            vehicle,
            axes=opt.axes,
            per_interval=opt.per_interval,
            drift_frequency=opt.drift_frequency,
            options=opt.loop,
        )
        bad = [c for c in checks if c.skipped is None and not c.passed]
        if not bad:
            break
        for c in bad:
            if c.kind == "slice" and c.label in index:
                ks = [index[c.label]]
            else:
                k = int(np.searchsorted(times, c.t)) - 1
                ks = [max(k, 0), min(k + 1, n - 1)]
            for k in ks:
                b = bands[c.axis]
                b[k] = b[k] / 2.0 if b[k] > 1e-3 else 0.0
    slices = []
    for s in design.slices:
        k = index[s.slice_name]
        row = new_sched.gains[s.axis]
        kw = {name: float(v[k]) for name, v in row.items()}
        slices.append(replace(s, gains=AxisGains(**{**s.gains.__dict__, **kw})))
    passed = all(c.passed for c in checks if c.skipped is None)
    note = (
        f"schedule smoothed (QP, band ±{band:.0%}, smoothness {smoothness:g}):"
        f" {'all verified points pass' if passed else 'some points fail'}"
    )
    return replace(
        design,
        vehicle=vehicle,
        schedule=new_sched,
        slices=tuple(slices),
        checks=checks,
        notes=(*design.notes, note),
    )
