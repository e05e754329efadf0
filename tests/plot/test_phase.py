"""Phase wrapping for Nichols/Bode charts: invariants of the wrap and of the offset choice."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rocketlin.plot import anchor_phase, choose_phase_offset, wrap_phase


@settings(max_examples=40, deadline=None)
@given(
    start=st.floats(-2000.0, 2000.0),
    slope=st.floats(-3000.0, 3000.0),
    offset=st.floats(-720.0, 0.0),
    window=st.sampled_from([360.0, 720.0]),
)
def test_wrapped_phase_is_congruent_and_inside_the_window(start, slope, offset, window):
    w = np.geomspace(0.1, 100.0, 400)
    ph = start + slope * np.log10(w)
    mdb = -10.0 * np.log10(w)
    wp = wrap_phase(w, ph, mdb, offset=offset, window=window)
    # each sample moved by whole windows and lands in [offset, offset + window)
    k = (ph - wp.point_phase_deg) / window
    assert np.allclose(k, np.round(k), atol=1e-9)
    assert np.all(wp.point_phase_deg >= offset - 1e-9)
    assert np.all(wp.point_phase_deg < offset + window + 1e-9)
    # one NaN break per cut; every finite polyline vertex inside the window (edges included)
    assert np.isnan(wp.phase_deg).sum() == wp.cuts
    fin = wp.phase_deg[np.isfinite(wp.phase_deg)]
    assert np.all((fin >= offset - 1e-9) & (fin <= offset + window + 1e-9))
    # number of cuts = number of window boundaries the unwrapped phase crosses
    expected = np.count_nonzero(np.diff(np.floor((ph - offset) / window)))
    assert wp.cuts == expected


def test_cut_edges_sit_on_the_window_boundary():
    w = np.geomspace(1.0, 10.0, 50)
    ph = np.linspace(-100.0, -500.0, 50)  # crosses -360 once for the window [-360, 0)
    wp = wrap_phase(w, ph, np.zeros(50), offset=-360.0, window=360.0)
    assert wp.cuts == 1
    i = int(np.flatnonzero(np.isnan(wp.phase_deg))[0])
    assert wp.phase_deg[i - 1] == pytest.approx(-360.0)
    assert wp.phase_deg[i + 1] == pytest.approx(0.0)
    # the edge frequency interpolates log-linearly where the phase is −360°
    f = (-360.0 + 100.0) / (-400.0)
    assert wp.omega[i - 1] == pytest.approx(10.0**f, rel=2e-2)


def test_offset_keeps_a_high_lobe_whole():
    """A lobe above 0 dB spanning −250°…−110° must not be cut; cuts go where |L| is small."""
    w = np.geomspace(0.1, 100.0, 2000)
    x = np.log10(w)
    ph = -180.0 + 70.0 * np.sin(2 * np.pi * x / 3.0) - 400.0 * np.clip(x - 1.0, 0.0, None)
    mag = np.where(x < 1.0, 3.0, 0.01)  # |L| = 3 on the lobe, 0.01 on the tail
    o = choose_phase_offset([(ph, mag)], window=360.0)
    lobe = ph[x < 1.0]
    k = np.floor((lobe - o) / 360.0)
    assert np.all(k == k[0]), "the lobe was cut"


def test_offset_ties_prefer_the_standard_window():
    ph = np.full(100, -180.0)
    assert choose_phase_offset([(ph, np.ones(100))]) == -540.0


def test_anchor_puts_the_anchor_phase_in_minus_360_to_0():
    w = np.geomspace(0.1, 10.0, 101)
    ph = np.linspace(200.0, 900.0, 101)
    out = anchor_phase(w, ph, 1.0)
    i = int(np.argmin(np.abs(np.log(w))))
    assert -360.0 <= out[i] < 0.0
    assert np.allclose((out - ph) % 360.0, 0.0, atol=1e-9) or np.allclose((ph - out) % 360.0, 0.0)


def test_bad_window_is_rejected():
    from rocketlin.errors import AnalysisError

    with pytest.raises(AnalysisError, match="multiple of 360"):
        choose_phase_offset([(np.zeros(3), np.ones(3))], window=200.0)
