"""The sampled-data comparison section (``rocketlin report --compare-sampling``).

Each row must be the margins of the loop analysed in that sampling model on its own (an
independent ``slice_margins`` call with the model forced), a folded bending mode must be named
with the alias frequency π/T-folding predicts, and a vehicle without a sample rate is refused.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from rocketlin.analysis import slice_margins
from rocketlin.cli import EXIT_BAD_INPUT, main
from rocketlin.loops import LoopOptions
from rocketlin.report.sampling import sampling_rows, sampling_section
from rocketlin.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ROOT / "vehicles" / "heavy_launcher.toml"
QUICK = ROOT / "vehicles" / "quickstart.toml"


@pytest.fixture(scope="module")
def heavy_liftoff():
    v = load_vehicle(HEAVY)
    # 10 Hz: the Nyquist frequency 31.4 rad/s lies below several bending modes
    v = dataclasses.replace(v, controller=dataclasses.replace(v.controller, sample_rate=10.0))
    ts = v.slices[0]
    comparison = {
        m: (slice_margins(v, ts, axis="pitch", options=LoopOptions(sampling=m)),)
        for m in ("half_period", "exact")
    }
    return v, ts, comparison


def test_rows_are_each_models_own_margins(heavy_liftoff):
    v, ts, comparison = heavy_liftoff
    rows = sampling_rows(comparison, v.criteria)
    assert [r.model for r in rows] == ["half_period", "exact"]
    for row in rows:
        r = comparison[row.model][0]
        c = r.report.classified
        assert row.stable == r.report.stable
        np.testing.assert_equal(
            (row.rigid_gm, row.rigid_pm), (c.rigid_gain_margin_db, c.rigid_phase_margin_deg)
        )
        np.testing.assert_equal(row.delay_margin, r.report.delay_margin)
    assert comparison["exact"][0].sampling == "exact"
    assert comparison["half_period"][0].sampling == "half_period"


def test_folded_mode_is_named_with_its_alias(heavy_liftoff):
    v, ts, comparison = heavy_liftoff
    exact = comparison["exact"][0]
    wn = np.pi * 10.0 * 2  # sampling frequency 2π·10 rad/s
    assert len(exact.aliases) >= 1  # modes above 31.4 rad/s exist at liftoff
    for _name, w, alias in exact.aliases:  # ω_a = |ω − k·ω_s| folded into [0, ω_s/2]
        k = np.round(w / wn)
        assert alias == pytest.approx(abs(w - k * wn), rel=1e-9)
    section = sampling_section(comparison, v.criteria, sample_rate=10.0)
    assert "Nyquist frequency 31.4 rad/s" in section.html
    row = sampling_rows(comparison, v.criteria)[1]
    folded = {name for name, _, _ in exact.aliases}
    if row.worst_flex.split()[0] in folded:
        assert "alias" in row.worst_flex
    assert len(section.figures) == 1


def test_cli_flag_adds_the_section_and_refuses_a_vehicle_without_a_rate(tmp_path, capsys):
    out = tmp_path / "r"
    main(["report", str(HEAVY), "--slices", "liftoff", "--axes", "pitch", "--format", "html",
          "--compare-sampling", "--out", str(out), "--quiet"])  # fmt: skip
    index = (out / "index.html").read_text(encoding="utf-8")
    assert "Sampled-data model comparison" in index
    assert "T/2 delay" in index and "exact (z)" in index
    capsys.readouterr()
    rc = main(["report", str(QUICK), "--slices", "max-q", "--format", "html",
               "--compare-sampling", "--out", str(tmp_path / "q"), "--quiet"])  # fmt: skip
    err = capsys.readouterr().err
    assert rc == EXIT_BAD_INPUT and "sample_rate" in err
