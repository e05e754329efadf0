"""Text summary of a :class:`~rocketlin.design.vehicle_design.VehicleDesign` (CLI, notebooks)."""

from __future__ import annotations

import numpy as np

__all__ = ["design_summary", "filter_text"]


def filter_text(f) -> str:
    """One-line description of a FilterSpec.

    Parameters
    ----------
    f : FilterSpec
        The filter.

    Returns
    -------
    str
        Kind, parameters (frequencies in rad/s) and path, e.g.
        ``lowpass2(omega=30, zeta=0.7) on command``.
    """

    def one(k, v):
        if isinstance(v, float):
            return f"{k}={v:.4g}"
        if hasattr(v, "keys") and "values" in v:  # scheduled against flight time
            vals = np.asarray(v["values"], dtype=float)
            return f"{k}={vals[0]:.4g}…{vals[-1]:.4g} at {len(vals)} times"
        return f"{k}={v}"

    params = ", ".join(one(k, v) for k, v in f.params.items())
    return f"{f.kind}({params}) on {f.path}" + (f" [{f.name}]" if f.name else "")


def _fmt(x: float, spec: str = ".2f") -> str:
    if x is None or (isinstance(x, float) and np.isnan(x)):
        return "-"
    if np.isinf(x):
        return "inf"
    return format(x, spec)


def design_summary(design) -> str:
    """Filters, gains and margins per point, binding criteria and the overall verdict.

    Parameters
    ----------
    design : VehicleDesign
        The design to summarise.

    Returns
    -------
    str
        Multi-line text.
    """
    opt = design.options
    v = design.vehicle
    lines = [
        f"{v.name}: {opt.method} design, objective {opt.objective}, axes {', '.join(opt.axes)},"
        f" {len(v.slices)} slices, schedule {opt.interpolation} ({design.elapsed:.1f} s,"
        f" {design.rounds} verification round(s))",
        "filters: " + ("; ".join(filter_text(f) for f in design.filters) or "none"),
        _sampling_line(design),
    ]
    lines += [f"  {n}" for n in design.notes]
    gains = {(s.slice_name, s.axis): s.gains for s in design.slices}
    head = (
        f"{'point':>28} {'axis':>5} {'kp':>7} {'kd':>7} {'ka':>9} {'wc':>6} {'PM':>6} {'aeroGM':>7}"
        f" {'rigGM':>6}  binding (value / required)        ok"
    )
    lines += [head, "-" * len(head)]
    for c in design.checks:
        if c.skipped is not None:
            lines.append(f"{c.label:>28} {c.axis:>5}  skipped: {c.skipped}")
            continue
        g = gains.get((c.label, c.axis)) or c.gains
        kp = _fmt(g.kp, ".3f") if g else "-"
        kd = _fmt(g.kd, ".3f") if g else "-"
        ka = _fmt(g.ka, ".2e") if g and g.ka else "0"
        bind = (
            f"{c.binding} ({_fmt(c.binding_value)} / {_fmt(c.binding_required)} {c.binding_unit})"
            if c.binding
            else (c.error or "")
        )
        lines.append(
            f"{c.label:>28} {c.axis:>5} {kp:>7} {kd:>7} {ka:>9} {_fmt(c.rigid_crossover):>6}"
            f" {_fmt(c.rigid_phase_margin_deg, '.1f'):>6} {_fmt(c.aero_gain_margin_db, '.1f'):>7}"
            f" {_fmt(c.rigid_gain_margin_db, '.1f'):>6}  {bind:<33} {'yes' if c.passed else 'NO'}"
        )
    n_ok = sum(c.passed for c in design.checks if c.skipped is None)
    n = sum(c.skipped is None for c in design.checks)
    skipped = sum(c.skipped is not None for c in design.checks)
    verdict = "all criteria met" if design.passed else "criteria NOT met"
    lines.append(
        f"result: {verdict} at {n_ok}/{n} verified loops"
        + (f" ({skipped} mid-point loop(s) skipped: configuration change)" if skipped else "")
    )
    b = design.binding
    if b is not None:
        lines.append(
            f"binding: {b.label} {b.axis} {b.binding} = {_fmt(b.binding_value)} {b.binding_unit}"
            f" (required {_fmt(b.binding_required)})"
        )
    return "\n".join(lines)


def _sampling_line(design) -> str:
    """Which flight-computer model the design was made and verified on."""
    from ..loops import LoopOptions, sampling_model

    ctl = design.vehicle.controller
    model = sampling_model(ctl, (design.options.loop or LoopOptions()).sampling)
    if model == "exact":
        return (f"sampling: exact sampled loop at {ctl.sample_rate:g} Hz (designed at"
                " z = e^(jωT) and verified in z)")  # fmt: skip
    if model == "half_period":
        return f"sampling: half-period model (hold T/2 = {500.0 / ctl.sample_rate:.1f} ms)"
    return "sampling: continuous (no flight-computer rate)"
