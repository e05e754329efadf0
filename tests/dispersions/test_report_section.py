"""The dispersions report section: tables, embedded charts, PDF figures; Nichols phase handling."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.dispersions import SerialExecutor, run_dispersions
from rocketlin.report import ReportSection
from rocketlin.report.dispersions import LOOP_METRICS, _nichols_pieces, dispersion_section

from .conftest import small_table


@pytest.fixture(scope="module")
def results(quick):
    from rocketlin.dispersions import spec_from_dict

    spec = spec_from_dict(small_table(), default_units="SI")
    return run_dispersions(quick, spec, cases=6, slices=("liftoff", "max-q"),
                           executor=SerialExecutor())  # fmt: skip


def test_section_has_tables_charts_and_pdf_figures(results):
    sec = dispersion_section(results, worst=2)
    assert isinstance(sec, ReportSection) and sec.title == "Dispersions"
    assert sec.html.count("data:image/png;base64,") == 2 * len(results.slices) == len(sec.figures)
    for metric in LOOP_METRICS:
        assert metric in sec.html
    for s in results.slices:
        assert f"{s.slice_name} (t = {s.t:g} s)" in sec.html
    assert "<script" not in sec.html


def test_tables_only_without_matplotlib_figures(results):
    sec = dispersion_section(results, charts=False)
    assert sec.figures == () and "<img" not in sec.html and "<table>" in sec.html


def test_nichols_pieces_wrap_the_exact_phase_into_the_window():
    w = np.geomspace(0.01, 100.0, 400)
    lv = 2.0 * np.exp(-1j * w * 0.2) / (1j * w + 1.0) / (1j * w)
    pieces = _nichols_pieces(w, lv)
    pts = np.vstack(pieces)
    assert pts.shape == (w.size, 2)  # cut into pieces, no point lost
    np.testing.assert_allclose(pts[:, 1], 20 * np.log10(np.abs(lv)), rtol=1e-12)
    assert np.all((pts[:, 0] >= -540.0) & (pts[:, 0] < 180.0))
    turns = (pts[:, 0] - np.degrees(np.angle(lv))) / 360.0
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
    i = np.flatnonzero((pts[:-1, 1] >= 0) & (pts[1:, 1] < 0))[0]  # the first 0 dB crossing
    assert -360.0 <= pts[i, 0] < 0.0
