"""One mode, two numbers on one slice page: checked against |L| of the loop and explained.

A gain-stabilised mode's classified margin is −|L| at its lobe peak; the GM of a phase
crossover inside that lobe is −|L| at the crossover. Both are checked here against L(jω)
evaluated independently (the loop's state space, a dense grid across the lobe).
"""

from __future__ import annotations

import numpy as np

from rocketlin.report.html import slice_body
from rocketlin.report.tables import CROSSINGS_NOTE, crossing_notes
from rocketlin.report.views import loop_view


def _dense_db(loop, w):
    a, b, c, d = (
        np.asarray(m) for m in (loop.system.A, loop.system.B, loop.system.C, loop.system.D)
    )
    n = a.shape[0]
    vals = np.array([(c @ np.linalg.solve(1j * x * np.eye(n) - a, b) + d)[0, 0] for x in w])
    return 20 * np.log10(np.abs(vals * np.exp(-1j * w * loop.delay)))


def test_both_numbers_are_right_and_explained(quickstart, quick_results):
    seen = 0
    for r in quick_results:
        rep = r.report
        cls = rep.classified
        notes = crossing_notes(r)
        assert len(notes) == len(rep.crossings.all)
        modes = {m.name: m for m in cls.modes}
        for c, k, n in zip(rep.crossings.all, cls.categories, notes, strict=True):
            m = modes.get(k)
            if c.kind != "phase" or m is None or m.stabilisation != "gain":
                continue
            seen += 1
            lo, hi = m.band
            w = np.linspace(lo, hi, 4001)
            peak = _dense_db(r.loop, w).max()
            assert abs(-m.margin - peak) < 0.05  # the mode's margin: −|L| at the lobe peak
            assert (
                abs(c.margin + _dense_db(r.loop, np.array([c.frequency]))[0]) < 0.01
            )  # −|L| there
            assert m.margin <= c.margin + 1e-9  # the peak is the lobe's largest |L|
            assert f"{m.margin:.2f} dB" in n and "lobe peak" in n
        if any(notes):
            page = slice_body(quickstart, r.slice_name, (), [(loop_view(r), [])])
            assert "lobe peak" in page and CROSSINGS_NOTE.split(".")[0] in page.replace(
                "&#x27;", "'"
            )
    assert seen >= 2  # the quick start has such pairs (max-q and burnout bend2, burnout slosh)
