"""Mode bands as the margins engine draws them (private).

Mirrors the documented rule of :mod:`rocketlin.analysis.classify`: mode i owns ω_i(1 ± β_i),
β_i = max(band, 5ζ_i), cut at the geometric mean of neighbouring mode frequencies.
"""

from __future__ import annotations

import numpy as np

from ..analysis import LoopMode, LoopModes


def mode_bands(modes: LoopModes) -> list[tuple[LoopMode, float, float]]:
    """(mode, lower, upper) in rad/s for every mode, sorted by frequency."""
    ms = sorted(modes.modes, key=lambda m: m.frequency)
    out = []
    for i, m in enumerate(ms):
        beta = max(modes.band, 5.0 * m.damping)
        lo, hi = m.frequency * (1 - beta), m.frequency * (1 + beta)
        if i > 0:
            lo = max(lo, float(np.sqrt(ms[i - 1].frequency * m.frequency)))
        if i + 1 < len(ms):
            hi = min(hi, float(np.sqrt(ms[i + 1].frequency * m.frequency)))
        out.append((m, lo, hi))
    return out
