"""What a report shows of one (slice, axis): the margin result, the sampled open loop, the model.

:func:`loop_view` samples the frequency response of the loop a
:class:`~rocketlin.analysis.vehicle.SliceMargins` carries — the loop exactly as analysed, with the
modes the classifier was given — so a chart never shows a different loop than its margins came
from, and no loop is built twice. A result without a loop (its analysis failed before the loop
existed) keeps its margins table and records why its charts are missing; nothing is raised, so one
bad slice never costs the others.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._frozen import value_object
from ..errors import RocketlinError
from ..plot.response import FrequencyResponse, frequency_response
from ..vehicle import gains_text, slice_summary
from ..vehicle.model import Vehicle

__all__ = ["LoopView", "loop_view", "slice_facts"]


@value_object
@dataclass(frozen=True)
class LoopView:
    """One (slice, axis) as the report shows it.

    Attributes
    ----------
    result : SliceMargins
    response : FrequencyResponse or None
        None when the result carries no loop (see ``error``).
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


def loop_view(result) -> LoopView:
    """Sample the analysed loop that ``result`` carries (module docstring).

    Parameters
    ----------
    result : SliceMargins
        From :func:`rocketlin.analysis.vehicle.slice_margins` or
        :func:`~rocketlin.analysis.vehicle.vehicle_margins`.

    Returns
    -------
    LoopView
    """
    loop = getattr(result, "loop", None)
    if loop is None:
        return LoopView(result, None, (), result.error or "the result carries no loop")
    try:
        extra = [] if result.report is None else [c.frequency for c in result.report.crossings.all]
        cls = None if result.report is None else result.report.classified
        if cls is not None:  # the modes' loaded resonances, where the charts mark them
            extra += [f for m in cls.modes for f in (m.peak_frequency, m.loaded_frequency)]
        resp = frequency_response(loop, modes=result.modes, extra=extra)
    except RocketlinError as exc:
        return LoopView(result, None, (), str(exc))
    return LoopView(result, resp, loop_facts(loop), None)


def loop_facts(loop) -> tuple[tuple[str, str], ...]:
    """Description lines of an assembled :class:`~rocketlin.loops.TVCLoop`."""
    plant = loop.plant
    kinds = {k: plant.kinds.count(k) for k in dict.fromkeys(plant.kinds)}
    g = loop.gains
    return (
        ("open-loop states", f"{loop.system.nstates} (plant {plant.system.nstates})"),
        ("plant coordinates", ", ".join(f"{n} {k}" for k, n in kinds.items())),
        ("formulation", ", ".join(f"{k} {v}" for k, v in plant.formulation.items()) or "—"),
        ("delay", f"{loop.delay * 1e3:.2f} ms ({loop.delay_model})"),
        ("sampling", _sampling_fact(loop)),
        ("gains", gains_text(g)),
        ("open-loop RHP poles", str(_unstable_poles(loop.system))),
    )  # fmt: skip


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
