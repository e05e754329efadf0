"""The sampled-data comparison section: every loop in the half-period model beside the exact one.

The flight computer is modelled two ways (:mod:`rocketlin.loops.tvc`): the zero-order hold as
its average delay T/2 in a continuous loop (``'half_period'``), and the exact sampled-data loop
in z — ZOH-exact plant, the computational delay as whole frames plus a fraction, the law's
filters as flown (``'exact'``). The exact loop shows what the T/2 model cannot: bending modes
above the Nyquist frequency folded into the control band (listed with their alias frequency)
and the hold's magnitude droop. This section puts the two side by side per slice and axis, so a
review sees where the simpler model is optimistic. Nothing here computes margins: it reads the
:class:`~rocketlin.analysis.SliceMargins` of both runs.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from .._frozen import value_object
from .figures import text_figure
from .section import ReportSection
from .tables import format_value, special_value_text

__all__ = ["SAMPLING_MODELS", "SamplingRow", "sampling_rows", "sampling_section"]

SAMPLING_MODELS = ("half_period", "exact")
"""The two sampling models compared, in table order."""

_LABELS = {"half_period": "T/2 delay", "exact": "exact (z)", "continuous": "continuous"}


@value_object
@dataclass(frozen=True)
class SamplingRow:
    """One loop in one sampling model.

    Attributes
    ----------
    slice_name : str
    t : float
        Flight time, s.
    axis : str
    model : str
        ``'half_period'``, ``'exact'`` or ``'continuous'``.
    stable : bool or None
        None when the loop could not be analysed (``error`` says why).
    crossover : float or None
        Rigid gain crossover, rad/s.
    rigid_gm, aero_gm : float or None
        dB (inf where the loop has no such crossover).
    rigid_pm : float or None
        deg.
    delay_margin : float or None
        s.
    worst_flex : str
        The bending mode nearest its requirement, with its margin (dB or deg) and, for a mode
        folded by the sampler, its alias frequency in rad/s; "—" when none.
    error : str or None
    """

    slice_name: str
    t: float
    axis: str
    model: str
    stable: bool | None
    crossover: float | None
    rigid_gm: float | None
    rigid_pm: float | None
    aero_gm: float | None
    delay_margin: float | None
    worst_flex: str
    error: str | None = None


def _worst_flex(result, criteria) -> str:
    c = result.report.classified
    if c is None:
        return "—"
    alias = {name: a for name, _, a in result.aliases}
    best = None
    for m in c.modes:
        if m.kind != "bending" or m.margin is None:
            continue
        need = (
            criteria.flex_gain_margin_db
            if m.stabilisation == "gain"
            else criteria.flex_phase_margin_deg
        )
        ratio = m.margin / need if need else m.margin
        if best is None or ratio < best[0]:
            best = (ratio, m)
    if best is None:
        return "—"
    m = best[1]
    text = format_value(m.margin, "dB" if m.stabilisation == "gain" else "deg")
    tag = f", alias {alias[m.name]:.1f} rad/s" if m.name in alias else ""
    return f"{m.name} {text}{tag}"


def sampling_rows(comparison: Mapping[str, Sequence], criteria) -> tuple[SamplingRow, ...]:
    """The rows of the comparison, slice by slice and axis by axis, models in the order given.

    Parameters
    ----------
    comparison : mapping of str to sequence of SliceMargins
        Sampling model → the results of every loop in that model (same loops in each).
    criteria : Criteria
        Requirements that rank the bending margins.

    Returns
    -------
    tuple of SamplingRow
    """
    by_key: dict[tuple[str, str], list[SamplingRow]] = {}
    order: list[tuple[str, str]] = []
    for model, results in comparison.items():
        for r in results:
            key = (r.slice_name, r.axis)
            if key not in by_key:
                by_key[key] = []
                order.append(key)
            if r.report is None:
                row = SamplingRow(r.slice_name, r.t, r.axis, model, None, None, None, None, None,
                                  None, "—", error=r.error)  # fmt: skip
            else:
                c = r.report.classified
                x = c.rigid_crossover if c is not None else None
                row = SamplingRow(
                    r.slice_name, r.t, r.axis, model, bool(r.report.stable),
                    x.frequency if x is not None else None,
                    c.rigid_gain_margin_db if c is not None else None,
                    c.rigid_phase_margin_deg if c is not None else None,
                    c.aero_gain_margin_db if c is not None else None,
                    r.report.delay_margin, _worst_flex(r, criteria),
                )  # fmt: skip
            by_key[key].append(row)
    return tuple(row for key in order for row in by_key[key])


def _num(x, fmt: str = ".2f") -> str:
    special = special_value_text(x)
    return special if special is not None else format(x, fmt)


def _cells(row: SamplingRow) -> list[str]:
    if row.stable is None:
        return [_LABELS.get(row.model, row.model), f"error: {row.error}", "", "", "", "", "", ""]
    delay = format_value(row.delay_margin, "s")
    return [
        _LABELS.get(row.model, row.model),
        "stable" if row.stable else "UNSTABLE",
        _num(row.crossover, ".3f"),
        _num(row.rigid_gm),
        _num(row.rigid_pm, ".1f"),
        _num(row.aero_gm),
        delay,
        row.worst_flex,
    ]


_HEAD = ("model", "closed loop", "rigid crossover rad/s", "rigid GM dB", "rigid PM °",
         "aero GM dB", "delay margin", "worst bending")  # fmt: skip


def sampling_section(
    comparison: Mapping[str, Sequence], criteria, *, sample_rate: float | None
) -> ReportSection:
    """The report section comparing the sampling models (module docstring).

    Parameters
    ----------
    comparison : mapping of str to sequence of SliceMargins
        Sampling model → results (:func:`sampling_rows`).
    criteria : Criteria
    sample_rate : float or None
        The flight computer's rate, Hz (None: the vehicle declares none).

    Returns
    -------
    ReportSection
    """
    esc = html.escape
    rows = sampling_rows(comparison, criteria)
    rate = f"{sample_rate:g} Hz" if sample_rate else "no sample rate declared"
    nyq = f" (Nyquist frequency {math.pi * sample_rate:.1f} rad/s)" if sample_rate else ""
    parts = [
        f'<p class="note">Flight computer at {esc(rate)}{esc(nyq)}. “T/2 delay”: the hold as its'
        " average delay in a continuous loop; “exact (z)”: the sampled-data loop in z with the"
        " computational delay and the law's discrete filters, where bending modes above the"
        " Nyquist frequency fold into the band (their alias frequency is listed). Where the two"
        " disagree, the exact model is the one the flight computer flies.</p>",
        '<table><tr><th class="l">slice</th><th class="l">axis</th>'
        + "".join(f"<th>{esc(h)}</th>" for h in _HEAD)
        + "</tr>",
    ]
    lines = [f"{'slice':<18}{'axis':<6}" + "".join(f"{h:<16}" for h in _HEAD[:-1]) + _HEAD[-1]]
    for row in rows:
        cells = _cells(row)
        cls = "" if row.stable else ' class="fail"'
        parts.append(
            f'<tr><td class="l">{esc(row.slice_name)} ({row.t:g} s)</td>'
            f'<td class="l">{esc(row.axis)}</td>'
            + "".join(f"<td{cls if i == 1 else ''}>{esc(c)}</td>" for i, c in enumerate(cells))
            + "</tr>"
        )
        lines.append(
            f"{row.slice_name:<18}{row.axis:<6}"
            + "".join(f"{c:<16}" for c in cells[:-1])
            + cells[-1]
        )
    parts.append("</table>")
    figure = text_figure("Sampled-data models: T/2 delay vs exact", "\n".join(lines))
    return ReportSection(
        title="Sampled-data model comparison", html="\n".join(parts), figures=(figure,)
    )
