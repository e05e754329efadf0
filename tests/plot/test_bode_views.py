"""Bode phase views (wrapped only beyond a span, marked) and the light log grid of the charts."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.plot import bode_plot, frequency_response
from rocketlin.plot._mpl import light_log_grid, new_figure
from rocketlin.plot.phase import anchor_frequency, anchor_phase


@pytest.fixture(scope="module")
def liftoff(liftoff_pitch):
    _, _, loop, sm, modes = liftoff_pitch
    return frequency_response(loop, modes=modes), sm.report


def _bode(resp, rep, **kw):
    fig = new_figure(figsize=(8, 6), layout=None)
    return bode_plot(resp, rep, ax=fig.subplots(2, 1, sharex=True), **kw)


def test_phase_wider_than_wrap_beyond_is_wrapped_into_the_window_and_says_so(liftoff):
    resp, rep = liftoff
    unwrapped = anchor_phase(resp.omega, resp.phase_deg, anchor_frequency(rep))
    span = unwrapped.max() - unwrapped.min()
    art = _bode(resp, rep, offset=-540.0, window=720.0, wrap_beyond=0.5 * span)
    assert art["wrapped"] and (art["offset"], art["window"]) == (-540.0, 720.0)
    x, y = (np.asarray(a, dtype=float) for a in art["phase"].get_data())
    ok = np.isfinite(y)
    assert ok.sum() >= resp.omega.size  # every sample drawn (NaN only at the cuts)
    assert np.all((y[ok] >= -540.0 - 1e-9) & (y[ok] <= 180.0 + 1e-9))
    # each drawn point is the loop's own unwrapped phase shifted by whole windows
    ref = np.interp(np.log(x[ok]), np.log(resp.omega), unwrapped)
    k = (ref - y[ok]) / 720.0
    assert np.allclose(k, np.round(k), atol=1e-6)
    assert art["phase"].axes.get_ylabel().endswith("wrapped")
    note = art["note"].get_text()
    assert (
        "wrapped into [−540°, 180°)" in note and f"{unwrapped.min():.0f}".replace("-", "−") in note
    )


def test_phase_within_wrap_beyond_stays_whole_and_unwrapped(liftoff):
    resp, rep = liftoff
    unwrapped = anchor_phase(resp.omega, resp.phase_deg, anchor_frequency(rep))
    span = unwrapped.max() - unwrapped.min()
    art = _bode(resp, rep, offset=-540.0, window=720.0, wrap_beyond=span + 1.0)
    assert not art["wrapped"] and "note" not in art
    y = np.asarray(art["phase"].get_ydata(), dtype=float)
    assert y.size == resp.omega.size and np.allclose(y, unwrapped)
    lo, hi = art["phase"].axes.get_ylim()
    assert lo < unwrapped.min() and hi > unwrapped.max()


def test_light_log_grid_draws_every_minor_decade_line_and_no_minor_ticks():
    fig = new_figure(figsize=(5, 3), layout=None)
    ax = fig.add_subplot()
    ax.semilogx([0.03, 400.0], [0.0, 1.0])
    ax.set_xlim(0.03, 400.0)
    n_before = len(ax.collections)
    light_log_grid(ax, "x")
    (grid,) = ax.collections[n_before:]
    xs = sorted(seg[0][0] for seg in grid.get_segments())
    want = [m * 10.0**k for k in range(-2, 3) for m in range(2, 10) if 0.03 < m * 10.0**k < 400.0]
    assert np.allclose(xs, sorted(want))
    assert all(seg[0][1] == 0.0 and seg[1][1] == 1.0 for seg in grid.get_segments())  # full height
    fig.canvas.draw()
    assert ax.xaxis.get_minorticklocs().size == 0
