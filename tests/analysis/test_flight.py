"""Margins over the whole flight, and the interpolated slice against the FEM solved at that time.

Truth: the example generators rebuild each vehicle with extra slices solved from the beam FEM
at interior times (``_fem_truth``), so the interpolated plant and its margins can be compared
with the plant the FEM gives there. Stated tolerances, by how far apart the deliveries are
(measured values in brackets; linear interpolation of a frequency that varies non-linearly with
the propellant load has an error growing with the square of the spacing):

- heavy launcher, deliveries 8.5–13 s apart (66 s, 77 s): bending frequencies 0.5 % [0.41 %];
  rigid GM 0.3 dB [0.02], rigid PM 0.5° [0.2°], aero GM 0.5 dB [0.32]; slosh and the first
  three bending pairs' margins 0.3 dB / 1° [0.05 dB / 0.35°]; same stability verdict;
- heavy launcher, deliveries 56–60 s apart (30 s, 110 s): frequencies 10 % [9.5 %], rigid GM
  1 dB [0.6], rigid PM 2° [1.4°]; same stability verdict; the liftoff→transonic interval has a
  pair with no match (MAC 0.25) that is kept, flagged;
- quick start, deliveries 30 s apart (18, 50, 55 s): frequencies 8 % [7.6 %], rigid PM 1.5°
  [0.94°], rigid GM 1.5 dB [0.98], delay margin 15 % [13 %]; same stability verdict;
- stage 2 of the heavy launcher (300 s between 155 s and 450 s, 7 shared stations): the first
  two bending pairs 0.5 % [0.3 %]; higher modes are far off [29 %] and partly unmatched —
  the slices there are flagged.

The times above sit near the middle of their intervals (w ≈ 0.5). Away from the middle
(w = 0.22…0.83: heavy 15, 64, 80.5, 125 s; quick start 10, 60 s) the widely spaced tolerances
hold unchanged [heavy 15 s: 7.4 %, rigid GM 0.24 dB, PM 0.38°; 125 s: 3.8 %, 0.01 dB, 1.1°;
quick start 10 s: 6.7 %, 0.41 dB, 0.89°, delay 8 %; 60 s: 4.2 %, 0.81 dB, 0.33°, delay 9 %].
Between the closely spaced heavy deliveries the error is *larger* off the middle than at it
(bend4 runs 136.4 → 144.7 rad/s over 70.5 → 83.5 s but is already 141.5 at 80.5 s: the FEM
frequency is not a parabola in time there), so those points have their own stated tolerances
(64 s, w = 0.24; 80.5 s, w = 0.77): the first three bending pairs 0.5 % [0.16 %], every mode
1.5 % [0.95 %]; rigid GM 0.3 dB [0.18], rigid PM 0.5° [0.27°], aero GM 0.5 dB [0.29]; slosh
and the first three pairs' margins 0.5 dB / 2.5° [0.33 dB / 2.1°].
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest

from rocketlin.analysis import flight_margins, slice_margins
from rocketlin.errors import AnalysisError
from rocketlin.vehicle import load_vehicle
from rocketlin.vehicle.interpolation import flight_events, slice_interpolator

from ._fem_truth import ROOT, heavy_with_truth, quickstart_with_truth

QUIET = pytest.mark.filterwarnings("ignore::rocketlin.vehicle.tracking.ModeTrackingWarning")


@pytest.fixture(scope="module")
def heavy_truth(tmp_path_factory):
    return heavy_with_truth(tmp_path_factory.mktemp("heavy_truth"))


@pytest.fixture(scope="module")
def quick_truth(tmp_path_factory):
    return quickstart_with_truth(tmp_path_factory.mktemp("quick_truth"))


def _verdicts(vehicle, ts):
    rep = slice_margins(vehicle, ts, axis="pitch").report
    return rep, {v.name: v.value for v in rep.verdicts}


def _compare(vehicle, truth, t, *, freq, rigid_gm, rigid_pm, aero_gm=None, delay=None,
             modes=None, mode_tol=(0.3, 1.0)):  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = slice_interpolator(vehicle).at(t)
    ts = truth[t]
    assert s.modes.count == ts.modes.count
    np.testing.assert_allclose(np.sort(s.modes.frequencies), np.sort(ts.modes.frequencies),
                               rtol=freq)  # fmt: skip
    rep_t, want = _verdicts(vehicle, ts)
    rep_i, got = _verdicts(vehicle, s)
    assert rep_i.stable == rep_t.stable
    assert got["rigid_gain_margin"] == pytest.approx(want["rigid_gain_margin"], abs=rigid_gm)
    assert got["rigid_phase_margin"] == pytest.approx(want["rigid_phase_margin"], abs=rigid_pm)
    if aero_gm is not None:
        assert got["aero_gain_margin"] == pytest.approx(want["aero_gain_margin"], abs=aero_gm)
    if delay is not None:
        assert got["delay_margin"] == pytest.approx(want["delay_margin"], rel=delay)
    for name in modes or ():
        tol = mode_tol[1] if name.endswith("phase_stabilised") else mode_tol[0]
        # nan on both sides: a mode the classification judges n/a in both slices
        assert got[name] == pytest.approx(want[name], abs=tol, nan_ok=True), name
    return s


@QUIET
@pytest.mark.parametrize("t", [66.0, 77.0])
def test_heavy_closely_spaced_deliveries_interpolate_to_the_fem(heavy_truth, t):
    v, truth = heavy_truth
    low = [n for n in _verdicts(v, truth[t])[1]
           if n.startswith(("slosh.lox", "slosh.fuel", "bend1.", "bend2.", "bend3."))]  # fmt: skip
    assert len(low) >= 6
    _compare(v, truth, t, freq=0.005, rigid_gm=0.3, rigid_pm=0.5, aero_gm=0.5, modes=low)


@QUIET
@pytest.mark.parametrize("t", [64.0, 80.5])
def test_heavy_closely_spaced_deliveries_away_from_the_middle(heavy_truth, t):
    """Interpolation weights 0.24 and 0.77 (module docstring for the stated tolerances)."""
    v, truth = heavy_truth
    low = [n for n in _verdicts(v, truth[t])[1]
           if n.startswith(("slosh.lox", "slosh.fuel", "bend1.", "bend2.", "bend3."))]  # fmt: skip
    assert len(low) >= 6
    s = _compare(v, truth, t, freq=0.015, rigid_gm=0.3, rigid_pm=0.5, aero_gm=0.5, modes=low,
                 mode_tol=(0.5, 2.5))  # fmt: skip
    np.testing.assert_allclose(np.sort(s.modes.frequencies)[:6],
                               np.sort(truth[t].modes.frequencies)[:6], rtol=0.005)  # fmt: skip


@QUIET
@pytest.mark.parametrize("t", [15.0, 30.0, 110.0, 125.0])
def test_heavy_widely_spaced_deliveries_within_their_stated_tolerance(heavy_truth, t):
    v, truth = heavy_truth
    s = _compare(v, truth, t, freq=0.10, rigid_gm=1.0, rigid_pm=2.0)
    if t in (15.0, 30.0):  # the liftoff → transonic pair with no match: kept and flagged
        assert "FLAGGED" in s.modes.source


@QUIET
def test_heavy_stage2_low_modes_and_flags(heavy_truth):
    v, truth = heavy_truth
    interp = slice_interpolator(v)
    s, ts = interp.at(300.0), truth[300.0]
    np.testing.assert_allclose(np.sort(s.modes.frequencies)[:4], np.sort(ts.modes.frequencies)[:4],
                               rtol=0.005)  # fmt: skip
    assert interp.notes(300.0) and s.modes.count == ts.modes.count


@pytest.mark.parametrize("t", [10.0, 18.0, 50.0, 55.0, 60.0])
def test_quickstart_interpolates_to_the_fem_within_its_tolerance(quick_truth, t):
    v, truth = quick_truth
    _compare(v, truth, t, freq=0.08, rigid_gm=1.5, rigid_pm=1.5, delay=0.15)


# --------------------------------------------------------------------------- flight_margins
@pytest.fixture(scope="module")
def quick_flight():
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    return v, flight_margins(v, step=10.0, axes=("pitch",))


def test_the_flight_grid_holds_slices_grid_times_and_events(quick_flight):
    v, fm = quick_flight
    ts = fm.times
    for s in v.slices:  # every delivered slice, not interpolated
        p = next(p for p in fm.points if p.t == s.t)
        assert p.kind == "slice" and not p.interpolated and p.label == s.name
    grid = [p.t for p in fm.points if p.kind == "grid"]
    np.testing.assert_allclose(grid, [10.0, 20.0, 30.0, 40.0, 50.0, 60.0])
    assert all(p.interpolated for p in fm.points if p.kind != "slice")
    events = {p.label: p.t for p in fm.points if p.kind == "event"}
    for e in flight_events(v):
        assert events[e.name.replace("_", "-")] == pytest.approx(e.t)
    assert list(ts) == sorted(ts) and ts[0] == v.slices[0].t and ts[-1] == v.slices[-1].t
    assert fm.gaps == ()


def test_each_point_is_the_analysis_of_the_interpolated_slice(quick_flight):
    """An independent recomputation at a grid time gives the same verdicts."""
    v, fm = quick_flight
    p = next(p for p in fm.points if p.t == 50.0)
    ref = slice_margins(v, slice_interpolator(v).at(50.0), axis="pitch").report
    assert [(x.name, x.value) for x in p.margins.report.verdicts] == [
        (x.name, x.value) for x in ref.verdicts
    ]


def test_the_worst_margin_is_the_minimum_over_every_point(quick_flight):
    v, fm = quick_flight
    w = fm.worst
    brute = min(
        ((x.value - x.required) / (abs(x.required) or 1.0), p.t, x.name)
        for p in fm.points
        if p.margins.report.stable
        for x in p.margins.report.verdicts
        if math.isfinite(x.value) and x.name != "closed_loop_stable"
    )
    assert all(p.margins.report.stable for p in fm.points)  # the quick start is stable throughout
    assert w.relative == pytest.approx(brute[0], rel=1e-12) and w.t == brute[1]
    assert brute[2].endswith(w.name.split(".")[-1])
    assert f"t = {w.t:g} s" in fm.summary()
    # it is found between the slices: the slices alone do not see it
    at_slices = min(
        (x.value - x.required) / (abs(x.required) or 1.0)
        for p in fm.points
        if not p.interpolated
        for x in p.margins.report.verdicts
        if math.isfinite(x.value) and x.name != "closed_loop_stable"
    )
    assert w.relative <= at_slices
    doc = fm.to_dict()
    assert doc["worst"][0]["t"] == w.t and len(doc["points"]) == len(fm.points)


def test_a_configuration_change_is_a_gap_not_a_blend():
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    last = replace(v.slices[2], slosh=())  # the tank's slosh gone: another configuration
    v = replace(v, slices=(*v.slices[:2], last))
    fm = flight_margins(v, step=10.0, axes=("pitch",), events=False)
    assert [(g.t_start, g.t_end) for g in fm.gaps] == [(35.0, 65.0)]
    assert "slosh tanks" in fm.gaps[0].reason
    assert not any(35.0 < p.t < 65.0 for p in fm.points)
    assert "no plant 35 … 65 s" in fm.summary()


def test_bad_step_is_refused():
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    with pytest.raises(AnalysisError, match="positive time"):
        flight_margins(v, step=0.0)


def test_crossover_floor_steps_are_where_the_floor_changes():
    from rocketlin.vehicle.model import Criteria, CrossoverFloor

    two = Criteria(min_crossover=(CrossoverFloor(0.0, 10.0, 1.0), CrossoverFloor(10.0, 65.0, 1.5)))
    assert two.crossover_floor_steps() == (0.0, 10.0, 65.0)  # 0 → 1, 1 → 1.5, 1.5 → 0
    same = Criteria(min_crossover=(CrossoverFloor(0.0, 10.0, 1.0), CrossoverFloor(10.0, 65.0, 1.0)))
    assert same.crossover_floor_steps() == (0.0, 65.0)  # equal floors meet: no step at 10 s
    narrow = Criteria(
        min_crossover=(CrossoverFloor(0.0, 65.0, 1.0), CrossoverFloor(19.9, 20.1, 3.0))
    )
    assert narrow.crossover_floor_steps() == (0.0, 19.9, 20.1, 65.0)
    assert narrow.min_crossover_at(19.9) == 3.0  # at a step the larger floor applies


def test_a_crossover_floor_step_between_grid_points_is_a_point_of_the_flight():
    """A floor that rises at 13.3 s — between the 20 s grid's points — is checked there, with
    the larger floor, against the loop's own crossover at that time."""
    from rocketlin.vehicle.model import CrossoverFloor

    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    floors = (CrossoverFloor(0.0, 13.3, 0.5), CrossoverFloor(13.3, 65.0, 0.9))
    v = replace(v, criteria=replace(v.criteria, min_crossover=floors))
    fm = flight_margins(v, step=20.0, axes=("pitch",), events=False)
    step = [p for p in fm.points if p.label == "crossover-floor-step"]
    assert [p.t for p in step] == [13.3] and step[0].kind == "event" and step[0].interpolated
    verdict = next(x for x in step[0].margins.report.verdicts if x.name == "rigid_crossover")
    assert verdict.required == pytest.approx(0.9)
    ref = slice_margins(v, slice_interpolator(v).at(13.3), axis="pitch").report
    wc = next(x for x in ref.verdicts if x.name == "rigid_crossover").value
    assert verdict.value == pytest.approx(wc, rel=1e-9) and verdict.value > 0.9
