"""``rocketlin dispersions --worst-case``: the deterministic worst case over the box beside the
Monte Carlo run, judged, stored, shown in the report section.

The truth is an independent sweep: the same dispersed case built at each of a grid of values of
the one dispersed parameter and analysed on its own; the search's worst case must be attained
(never better than any swept value, up to the search tolerance) and the verdict must follow the
requirement the Monte Carlo statistics use.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rocketlin.analysis import slice_margins
from rocketlin.cli import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK, main
from rocketlin.dispersions import (
    dispersed_case,
    load_results,
    load_vehicle_with_dispersions,
    margin_metric,
)
from rocketlin.report.dispersions import dispersion_section

ROOT = Path(__file__).resolve().parents[2]
QUICK = ROOT / "vehicles" / "quickstart.toml"
METRIC = "bend1.pitch.gain_margin_db"
SPEC = """[dispersions]
sampling = "random"
seed = 3
cases = 3
criteria = "dispersed"
[[dispersions.parameters]]
name = "f1"
target = "mode.frequency"
modes = ["bend1.pitch"]
distribution = "uniform"
low = 0.85
high = 1.15
"""


def test_worst_case_is_attained_judged_stored_and_reported(tmp_path, capsys):
    spec_file = tmp_path / "one.toml"
    spec_file.write_text(SPEC)
    out = tmp_path / "run"
    rc = main(["dispersions", str(QUICK), "--spec", str(spec_file), "--slice", "max-q",
               "--serial", "--no-nichols", "--out", str(out), "--worst-case", METRIC])  # fmt: skip
    text = capsys.readouterr().out
    res = load_results(out)
    (wc,) = res.worst_cases
    assert (wc.slice_name, wc.axis, wc.metric) == ("max-q", "pitch", METRIC)
    assert wc.result.method == "exact-1d"
    # an independent sweep of the same box: the worst case is never better than a swept value
    vehicle, spec = load_vehicle_with_dispersions(QUICK, spec_path=spec_file)
    ts = next(s for s in vehicle.slices if s.name == "max-q")
    swept = []
    for x in np.linspace(0.85, 1.15, 13):
        vc, sc = dispersed_case(vehicle, ts, spec, {"f1[bend1.pitch]": x})
        r = slice_margins(vc, sc, axis="pitch", dispersed=True)
        swept.append(margin_metric(r.report, METRIC))
    assert wc.result.value <= min(swept) + 1e-6
    x_wc = wc.result.point["f1[bend1.pitch]"]
    assert 0.85 <= x_wc <= 1.15
    # and no better than a fine sweep around its point (a gain margin falling towards the edge
    # where the lobe reaches 0 dB and the mode turns phase-stabilised is steep: ~60 dB per unit)
    fine = []
    for x in np.clip(np.linspace(x_wc - 0.004, x_wc + 0.004, 17), 0.85, 1.15):
        vc, sc = dispersed_case(vehicle, ts, spec, {"f1[bend1.pitch]": x})
        fine.append(
            margin_metric(slice_margins(vc, sc, axis="pitch", dispersed=True).report, METRIC)
        )
    assert wc.result.value <= min(fine) + 1e-6
    assert wc.result.value >= 0.0  # a gain-stabilised mode's margin: its lobe peak is below 0 dB
    # the value at the reported point is the reported value (it is attained, not extrapolated)
    vc, sc = dispersed_case(vehicle, ts, spec, dict(wc.result.point))
    at = margin_metric(slice_margins(vc, sc, axis="pitch", dispersed=True).report, METRIC)
    assert at == pytest.approx(wc.result.value, abs=1e-9)
    # judged against the dispersed requirement of the run's statistics
    sd = res.get("max-q", "pitch")
    req = sd.metric_statistics(METRIC, worst=0).required
    assert req == vehicle.criteria.dispersed_gain_margin_db  # a gain-stabilised mode, dispersed
    row = next(line for line in text.splitlines() if METRIC in line and "max-q" in line)
    verdict_fail = wc.result.value < req
    assert ("FAIL" in row) == verdict_fail
    mc_ok = sd.fraction_passed == 1.0
    assert rc == (EXIT_OK if (mc_ok and not verdict_fail) else EXIT_CRITERIA)
    # the report section shows the table with the same numbers
    html = dispersion_section(res, charts=False).html
    assert "Worst cases over the dispersion box" in html and METRIC in html


def test_unknown_worst_case_metric_exits_2_before_any_case(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["dispersions", str(QUICK), "--serial", "--out", str(out),
               "--worst-case", "wobble_db"])  # fmt: skip
    err = capsys.readouterr().err
    assert rc == EXIT_BAD_INPUT and "wobble_db" in err and "rigid_phase_margin_deg" in err
    assert not out.exists()
