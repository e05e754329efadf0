"""The s-plane's symlog axes: plain-text powers of ten, few enough not to overprint."""

from __future__ import annotations

import numpy as np

from rocketlin.plot._mpl import new_figure
from rocketlin.plot.nyquist import _power_label, s_plane_plot


def test_power_labels():
    assert _power_label(0.0) == "0"
    assert _power_label(1e3) == "10³"
    assert _power_label(-0.1) == "−10⁻¹"
    assert _power_label(1e-12) == "10⁻¹²"
    assert _power_label(20.0) == ""  # not a decade: unlabelled


def test_s_plane_ticks_are_plain_and_few():
    poles = np.array([-1e6, -30 + 300j, -30 - 300j, 0.5, -1e-3])
    zeros = np.array([2e5, -5 + 40j, -5 - 40j])
    ax = new_figure().add_subplot()
    s_plane_plot(poles, zeros, poles * 1.1, ax=ax)
    ax.figure.canvas.draw()
    for axis in (ax.xaxis, ax.yaxis):
        labels = [t.get_text() for t in axis.get_ticklabels() if t.get_text()]
        assert labels and not any("$" in t for t in labels)  # no mathtext
        assert len(labels) <= 12
