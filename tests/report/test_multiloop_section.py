"""The three-axis report section and its σ plots."""

from __future__ import annotations

import numpy as np
import pytest
from analysis.threeaxis_vehicles import symmetric_vehicle

from rocketlin.analysis import three_axis_margins
from rocketlin.plot import multiloop_history_plot, singular_value_plot
from rocketlin.report import ReportSection, multiloop_section, three_axis_text


@pytest.fixture(scope="module")
def result():
    v = symmetric_vehicle()
    return three_axis_margins(v, v.slices[0])


def test_section_tables_and_figures(result):
    s = multiloop_section([result])
    assert isinstance(s, ReportSection) and s.title == "Three-axis coupled loops"
    assert s.html.count("<table") == 2 and "cmd.roll alone" in s.html
    assert len(s.figures) == 2  # history + one slice's σ charts
    assert s.html.count("data:image/png;base64") == 2
    text = three_axis_text(result)
    assert "simultaneous disk margin at the actuator inputs (3 channels" in text
    assert f"α = {result.input_disk.alpha:.3g}" in text


def test_singular_value_plot_draws_the_data(result):
    sv = result.input_sigma
    art = singular_value_plot(sv, disk=result.input_disk)
    y = art["min"].get_ydata()
    np.testing.assert_allclose(y, 20 * np.log10(sv.sigma_i_plus_l[:, -1]))
    assert art["marker"] is not None and len(art["lines"]) == 3
    art = singular_value_plot(sv, which="i_plus_l_inv")
    np.testing.assert_allclose(art["min"].get_ydata(), 20 * np.log10(sv.sigma_i_plus_l_inv[:, -1]))
    with pytest.raises(ValueError, match="which"):
        singular_value_plot(sv, which="sensitivity")
    h = multiloop_history_plot([result])
    assert h["input"].get_ydata()[0] == pytest.approx(result.input_disk.gain_margin_db)
