"""One Nichols phase window per axis that keeps every lobe whole; the Bode phase never clipped.

References are the loop's own continuous phase, computed here from L(jω) with numpy.unwrap
(the plotted grid steps ≤ 3°, so the unwrap is exact), and the lobes as runs of |L| > −20 dB.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.plot import bode_plot, choose_phase_window, nichols_plot
from rocketlin.plot._mpl import new_figure
from rocketlin.report.figures import nichols_figure, overlay_figure, overlay_window
from rocketlin.report.views import loop_view

THRESHOLD_DB = -20.0
CLEARANCE = 10.0


def _own_phase(resp) -> np.ndarray:
    return np.degrees(np.unwrap(np.angle(resp.values)))


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    out, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        if not m and start is not None:
            out.append((start, i))
            start = None
    if start is not None:
        out.append((start, len(mask)))
    return out


@pytest.fixture(scope="module")
def views(quick_results):
    return [loop_view(r) for r in quick_results]


def _check_whole(line, offset, window):
    """Cuts (NaN rows) only where the gain at the cut is below the threshold; every point
    above it at least the clearance inside the window."""
    x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
    for i in np.flatnonzero(np.isnan(x)):
        assert y[i - 1] <= THRESHOLD_DB + 1e-9 and y[i + 1] <= THRESHOLD_DB + 1e-9, (
            f"curve cut at {y[i - 1]:.1f} dB, phase {x[i - 1]:.0f}°"
        )
    high = np.isfinite(x) & (y > THRESHOLD_DB)
    assert np.all(x[high] >= offset + CLEARANCE - 1e-9)
    assert np.all(x[high] <= offset + window - CLEARANCE + 1e-9)


@pytest.mark.parametrize("axis", ["pitch", "yaw"])
def test_slice_charts_and_overlay_share_one_window_with_every_lobe_whole(quickstart, views, axis):
    offset, window = overlay_window(views, axis)
    vs = [v for v in views if v.result.axis == axis]
    # the window is as wide as the widest lobe needs, in the loop's own unwrapped phase
    widest = max(np.ptp(_own_phase(v.response)[a:b]) for v in vs
                 for a, b in _runs(v.response.magnitude_db > THRESHOLD_DB))  # fmt: skip
    assert window >= widest + 2 * CLEARANCE and window % 360.0 == 0.0
    fig = overlay_figure(views, quickstart.criteria, axis, offset, window)
    ax_overlay = fig.axes[0]
    assert ax_overlay.get_xlim() == pytest.approx((offset, offset + window))
    for line in ax_overlay.get_lines()[: len(vs)]:
        _check_whole(line, offset, window)
    for v in vs:
        page = nichols_figure(v, quickstart.criteria, offset, window)
        assert page.axes[0].get_xlim() == pytest.approx(ax_overlay.get_xlim())
        _check_whole(page.axes[0].get_lines()[0], offset, window)


def test_burnout_slosh_lobe_is_whole_and_clear_of_the_edge(quickstart, views):
    """The lobe the issue saw flat against the edge: 13–16 rad/s at burnout."""
    offset, window = overlay_window(views, "pitch")
    v = next(v for v in views if v.result.slice_name == "burnout" and v.result.axis == "pitch")
    w, mdb = v.response.omega, v.response.magnitude_db
    runs = [(a, b) for a, b in _runs(mdb > THRESHOLD_DB) if w[a] > 12.5 and w[b - 1] < 17.0]
    assert runs, "no slosh lobe above -20 dB near 14 rad/s"
    art = nichols_plot(
        v.response, v.result.report, offset=offset, window=window, ax=new_figure().add_subplot()
    )
    drawn = art["curves"][0]
    x, y = np.asarray(drawn.get_xdata(), float), np.asarray(drawn.get_ydata(), float)
    for a, b in runs:
        own = _own_phase(v.response)[a:b]
        # the drawn lobe: the drawn points at the lobe's gains, in one piece, same extent
        sel = np.isin(y, mdb[a:b])
        assert not np.isnan(x[np.flatnonzero(sel)[0] : np.flatnonzero(sel)[-1] + 1]).any()
        assert np.ptp(x[sel]) == pytest.approx(np.ptp(own), abs=1e-6)
        assert x[sel].min() >= offset + CLEARANCE and x[sel].max() <= offset + window - CLEARANCE


def test_window_wider_than_720_when_lobes_do_not_fit():
    """A lobe 900° wide (a delayed loop above −20 dB over many turns) needs 1080°; two
    600° lobes 400° apart cannot share a 720° window either."""
    ph = np.linspace(0.0, -900.0, 500)
    o, w = choose_phase_window([(ph, np.ones(500))])
    assert w == 1080.0 and o + CLEARANCE <= -900.0 and 0.0 <= o + w - CLEARANCE
    a = np.linspace(0.0, -600.0, 300)
    b = np.linspace(-400.0, -1000.0, 300)
    gap = np.full(5, -1000.0)
    ph = np.concatenate([a, gap, b])
    mag = np.concatenate([np.ones(300), np.full(5, 0.01), np.ones(300)])
    o, w = choose_phase_window([(ph, mag)])
    assert w > 720.0
    for lobe in (a, b):
        k = np.floor((np.array([lobe.min() - CLEARANCE, lobe.max() + CLEARANCE]) - o) / w)
        assert k[0] == k[1], "a lobe crosses the window edge"


def test_bode_phase_is_the_whole_unwrapped_phase(views):
    for v in views:
        fig = new_figure()
        art = bode_plot(v.response, v.result.report, ax=fig.subplots(2, 1, sharex=True))
        y = np.asarray(art["phase"].get_ydata(), float)
        assert not np.isnan(y).any() and y.size == v.response.omega.size  # never cut
        turns = (y - _own_phase(v.response)) / 360.0
        assert np.allclose(turns, np.round(turns[0]), atol=1e-9)  # the same curve, shifted by turns
        lo, hi = art["axes"][1].get_ylim()
        assert lo < y.min() and y.max() < hi  # never clipped
