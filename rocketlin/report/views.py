"""What a report shows of one (slice, axis): the margin result, the sampled open loop, the model.

:func:`loop_view` rebuilds the TVC loop of a :class:`~rocketlin.analysis.vehicle.SliceMargins`
(:func:`rocketlin.loops.tvc_loop`, the same options as the analysis) to sample its frequency
response for the charts. A loop that cannot be rebuilt keeps its margins and records why its
charts are missing; nothing is raised, so one bad slice never costs the others.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analysis.vehicle import loop_modes
from ..errors import RocketlinError
from ..loops import LoopOptions, tvc_loop
from ..plot.response import FrequencyResponse, frequency_response
from ..vehicle import slice_summary
from ..vehicle.model import Vehicle

__all__ = ["LoopView", "loop_view", "slice_facts"]


@dataclass(frozen=True)
class LoopView:
    """One (slice, axis) as the report shows it.

    Attributes
    ----------
    result : SliceMargins
    response : FrequencyResponse or None
        None when the loop could not be rebuilt (see ``error``).
    loop_facts : tuple of (str, str)
        Loop and model description lines (states, delay model, formulation, gains).
    error : str or None
        Why the charts are missing.
    """

    result: object
    response: FrequencyResponse | None
    loop_facts: tuple[tuple[str, str], ...] = field(default=())
    error: str | None = None

    @property
    def key(self) -> tuple[str, str]:
        """(slice name, axis)."""
        return (self.result.slice_name, self.result.axis)


def loop_view(vehicle: Vehicle, result, *, options: LoopOptions | None = None) -> LoopView:
    """Rebuild and sample the loop of ``result`` (module docstring)."""
    try:
        s = next(x for x in vehicle.slices if x.name == result.slice_name and x.t == result.t)
    except StopIteration:
        return LoopView(
            result, None, (), f"slice {result.slice_name!r} is not in vehicle {vehicle.name!r}"
        )
    try:
        loop = tvc_loop(vehicle, s, axis=result.axis, options=options)
        modes = loop_modes(s, result.axis)
        extra = [] if result.report is None else [c.frequency for c in result.report.crossings.all]
        resp = frequency_response(loop, modes=modes, extra=extra)
    except RocketlinError as exc:
        return LoopView(result, None, (), str(exc))
    plant = loop.plant
    kinds = {k: plant.kinds.count(k) for k in dict.fromkeys(plant.kinds)}
    g = loop.gains
    facts = (
        ("open-loop states", f"{loop.system.nstates} (plant {plant.system.nstates})"),
        ("plant coordinates", ", ".join(f"{n} {k}" for k, n in kinds.items())),
        ("formulation", ", ".join(f"{k} {v}" for k, v in plant.formulation.items()) or "—"),
        ("delay", f"{loop.delay * 1e3:.2f} ms ({loop.delay_model})"),
        ("sampling", _sampling_fact(loop)),
        ("gains", f"kp {g.kp:.4g} rad/rad, kd {g.kd:.4g} s, ki {g.ki:.4g} 1/s, ka {g.ka:.4g} rad/(m/s²)"),
        ("open-loop RHP poles", str(_unstable_poles(loop.system))),
    )  # fmt: skip
    return LoopView(result, resp, facts, None)


def _sampling_fact(loop) -> str:
    """Which flight computer model the loop uses (half-period delay, exact in z, continuous)."""
    if loop.sampling == "exact":
        return f"exact sampled-data loop in z, T = {loop.sample_period * 1e3:.2f} ms"
    if loop.sampling == "half_period":
        return "hold as its average delay T/2 (continuous law)"
    return "continuous (no sampler)"


def _unstable_poles(system) -> int:
    """Open-loop poles in the right half plane (outside the unit circle for a discrete loop)."""
    p = system.poles()
    return int(np.sum(np.abs(p) > 1.0) if system.dt is not None else np.sum(np.real(p) > 0))


def slice_facts(vehicle: Vehicle, slice_name: str) -> tuple[tuple[str, str], ...]:
    """Model summary lines of one slice (mass properties, μ_α, μ_c, modes, slosh)."""
    s = next((x for x in vehicle.slices if x.name == slice_name), None)
    if s is None:
        return (("slice", f"{slice_name} not found"),)
    sm = slice_summary(vehicle, s)
    freqs = ", ".join(f"{f:.2f}" for f in sm.mode_frequencies_hz) or "none"
    slosh = ", ".join(f"{n} {f:.2f}" for n, f in sm.slosh_frequencies_hz) or "none"
    return (
        ("flight time", f"{s.t:g} s"),
        ("Mach, q̄, V", f"{s.mach:g}, {s.qbar / 1e3:.2f} kPa, {s.velocity:.1f} m/s"),
        ("mass, x_cg", f"{s.mass.mass / 1e3:.2f} t, {sm.x_cg:.3f} m"),
        ("thrust", ", ".join(f"{k} {v / 1e3:.1f} kN" for k, v in s.thrust.items()) or "none"),
        ("axial acceleration", f"{sm.axial_acceleration:.3f} m/s²"),
        ("μ_α (aero)", f"{sm.mu_alpha:.4f} 1/s²"),
        ("μ_c (control)", f"{sm.mu_c:.4f} 1/s²"),
        ("bending modes [Hz]", freqs),
        ("slosh [Hz]", slosh),
        ("mode data", s.modes.source or "—"),
    )
