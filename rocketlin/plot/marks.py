"""Where marks go on a frequency-response chart: mode resonances and frequency ticks; labels
placed without overprinting.

A mode is marked at its *loaded* resonance from the classification — the peak of |L(jω)| the
classifier measured (:class:`~rocketlin.analysis.ModeMargin` ``peak_frequency``), or, for a mode
without a lobe of its own (it shares one with a coupled mode of the same frequency, or makes no
peak), the frequency of its own pole pair in the loop (``loaded_frequency``) — never at the data
frequency of the mode, which the loop's coupling (control, aerodynamics, the other modes) moves.
A classified mode with neither (no pole pair of the loop belongs to it) is not marked. Only when
no report classifies the mode is the largest |L| within ±15 % of the data frequency used. No
matplotlib here apart from the label placement, which works in display points.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["ModeMark", "mode_marks", "frequency_ticks", "place_labels"]


@dataclass(frozen=True)
class ModeMark:
    """A mode's mark: its name and kind, the frequency (rad/s) and index of the grid point."""

    name: str
    kind: str
    frequency: float
    index: int


def mode_marks(response, report=None) -> list[ModeMark]:
    """Loaded resonance of every mode of ``response`` (module docstring)."""
    w = response.omega
    if not w.size:
        return []
    mag = np.abs(response.values)
    classified = {}
    cls = getattr(report, "classified", None) if report is not None else None
    for m in getattr(cls, "modes", ()) or ():
        f = None
        for attr in ("peak_frequency", "loaded_frequency"):
            x = getattr(m, attr, None)
            if x is not None and np.isfinite(x) and x > 0:
                f = float(x)
                break
        classified[getattr(m, "name", "")] = f
    out = []
    for m in response.modes:
        f = classified.get(m.name)
        if m.name in classified and f is None:
            continue  # classified, but no pole pair of the loop is this mode's
        if f is None:
            band = (w >= 0.85 * m.frequency) & (w <= 1.15 * m.frequency)
            f = float(w[band][np.argmax(mag[band])]) if band.any() else float(m.frequency)
        if not w[0] <= f <= w[-1]:
            continue
        j = int(np.argmin(np.abs(np.log(w / f))))
        out.append(ModeMark(m.name, m.kind, f, j))
    return out


def frequency_ticks(
    omega: np.ndarray, *, per_decade: Sequence[float] = (1.0, 3.0)
) -> list[tuple[int, float]]:
    """(grid index, ω) nearest to ω = k·10^n rad/s (k in ``per_decade``) inside the grid."""
    if omega.size < 2:
        return []
    lo, hi = np.floor(np.log10(omega[0])), np.ceil(np.log10(omega[-1]))
    out = {}
    for n in np.arange(lo, hi + 1):
        for k in per_decade:
            f = float(k * 10.0**n)
            if omega[0] < f < omega[-1]:
                out.setdefault(int(np.argmin(np.abs(np.log(omega / f)))), f)
    return sorted(out.items())


_OFFSETS = ((5, 5), (5, -11), (-8, 9), (-8, -15), (8, 16), (8, -22), (-12, 21), (-12, -27),
            (14, 28), (14, -34))  # fmt: skip


def place_labels(ax, items, *, fontsize: float = 7.0) -> list:
    """Annotate (x, y, text, colour) ``items`` on ``ax`` so that no two labels overlap.

    Each label tries offsets around its point in turn and takes the first whose box (estimated
    from the text length, in display points) is free of those placed before; the last offset
    is used when all are taken. Call after the axes limits are set.
    """
    placed: list[tuple[float, float, float, float]] = []
    texts = []
    to_pt = 72.0 / ax.figure.dpi
    for x, y, text, colour in items:
        px, py = ax.transData.transform((x, y)) * to_pt
        w, h = 0.6 * fontsize * len(text), 1.2 * fontsize
        choice = _OFFSETS[-1]
        for dx, dy in _OFFSETS:
            x0 = px + dx if dx >= 0 else px + dx - w
            box = (x0, py + dy, x0 + w, py + dy + h)
            if not any(_overlap(box, b) for b in placed):
                choice = (dx, dy)
                placed.append(box)
                break
        dx, dy = choice
        texts.append(ax.annotate(text, (x, y), xytext=(dx, dy), textcoords="offset points",
                                 fontsize=fontsize, color=colour, ha="left" if dx >= 0 else "right",
                                 zorder=7))  # fmt: skip
    return texts


def _overlap(a, b) -> bool:
    return not (a[2] <= b[0] or b[2] <= a[0] or a[3] <= b[1] or b[3] <= a[1])
