"""Dispersions between the delivered slices go through the vehicle layer's one interpolation
rule: a dispersed case at an interior time is the interpolated nominal slice, dispersed."""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.analysis.vehicle import slice_margins
from rocketlin.dispersions import (
    DispersionSpecError,
    NicholsGrid,
    SerialExecutor,
    dispersed_case,
    dispersion_slices,
    load_results,
    run_dispersions,
)
from rocketlin.vehicle import slice_interpolator

OFF = NicholsGrid(enabled=False)
N = 5
# quick start slices at 1, 35 and 65 s: interior times at weights 0.26, 0.5 and 0.83
TIMES = (10.0, 50.0, 60.0)


def _metrics(report) -> dict[str, float]:
    c = report.classified
    out = {
        "rigid_phase_margin_deg": c.rigid_phase_margin_deg,
        "rigid_gain_margin_db": np.inf
        if c.rigid_gain_margin_db is None
        else c.rigid_gain_margin_db,
        "aero_gain_margin_db": np.inf if c.aero_gain_margin_db is None else c.aero_gain_margin_db,
        "delay_margin_s": report.delay_margin,
    }
    for m in c.modes:
        kind = "gain_margin_db" if m.stabilisation == "gain" else "phase_margin_deg"
        out[f"{m.name}.{kind}"] = m.margin
    return {k: float(v) for k, v in out.items()}


@pytest.fixture(scope="module")
def between(quick, small_spec):
    return run_dispersions(quick, small_spec, cases=N, times=TIMES, executor=SerialExecutor(),
                           nichols=OFF)  # fmt: skip


def test_a_dispersion_at_an_interior_time_equals_dispersing_the_interpolated_slice(
    quick, small_spec, between
):
    interp = slice_interpolator(quick)
    assert [s.t for s in between.slices] == list(TIMES)
    for sd in between.slices:
        assert sd.interpolated and sd.slice_name == f"t={sd.t:g}s"
        nominal_slice = interp.at(sd.t)
        nominal = slice_margins(quick, nominal_slice, axis="pitch").report
        for k, v in _metrics(nominal).items():
            assert sd.nominal["metrics"][k] == pytest.approx(v, rel=1e-9, abs=1e-12), (sd.t, k)
        for case in range(N):
            row = sd.draws[case]
            v_c, ts_c = dispersed_case(quick, nominal_slice, small_spec, row)
            assert ts_c.t == sd.t
            want = slice_margins(v_c, ts_c, axis="pitch").report
            assert bool(sd.stable[case]) == want.stable
            got = {k: sd.metrics[k][case] for k in _metrics(want)}
            for k, v in _metrics(want).items():
                assert got[k] == pytest.approx(v, rel=1e-9, abs=1e-12), (sd.t, case, k)


def test_between_slices_is_not_the_nearest_slice_dispersed(quick, small_spec, between):
    """The case at 10 s differs from the same draws applied to the 1 s slice (or the 35 s one):
    a run that snapped to a delivered slice would fail the test above and this one."""
    sd = between.get("t=10s")
    for s in quick.slices[:2]:
        v_c, ts_c = dispersed_case(quick, s, small_spec, sd.draws[0])
        near = _metrics(slice_margins(v_c, ts_c, axis="pitch").report)
        k = "rigid_phase_margin_deg"
        assert abs(near[k] - sd.metrics[k][0]) > 0.1, s.name


def test_random_draws_between_slices_are_those_of_the_slices(quick, small_spec, between):
    """Random sampling: case i is the same dispersed vehicle along the flight."""
    at_slices = run_dispersions(quick, small_spec, cases=N, slices=["max-q"],
                                executor=SerialExecutor(), nichols=OFF)  # fmt: skip
    ref = at_slices.slices[0]
    for sd in between.slices:
        assert sd.columns == ref.columns
        np.testing.assert_array_equal(sd.draws, ref.draws)


def test_times_and_slices_together_in_flight_order_and_a_slice_time_is_the_slice(quick):
    chosen = dispersion_slices(quick, ["burnout"], [50.0, 35.0, 1.0])
    assert [(ts.t, i) for ts, i, _ in chosen] == [(1.0, 0), (35.0, 1), (50.0, -1), (65.0, 2)]
    assert chosen[0][0] is quick.slices[0] and chosen[1][0] is quick.slices[1]
    assert dispersion_slices(quick) == tuple((s, k, ()) for k, s in enumerate(quick.slices))


@pytest.mark.parametrize("t", [0.5, 70.0, float("nan"), "abc"])
def test_a_time_outside_the_slices_is_refused_before_any_case_runs(quick, small_spec, t):
    with pytest.raises(DispersionSpecError, match="dispersion|flight times"):
        run_dispersions(quick, small_spec, cases=2, times=[t], executor=SerialExecutor())


def test_a_time_across_staging_is_refused_naming_the_slices(heavy):
    vehicle, spec = heavy
    k = next(i for i in range(len(vehicle.slices) - 1)
             if set(vehicle.slices[i].thrust) != set(vehicle.slices[i + 1].thrust))  # fmt: skip
    a, b = vehicle.slices[k], vehicle.slices[k + 1]
    t = 0.5 * (a.t + b.t)
    with pytest.raises(DispersionSpecError, match=f"t = {t:g} s.*configuration"):
        run_dispersions(vehicle, spec, cases=2, times=[t], executor=SerialExecutor())


def test_the_interpolated_flag_survives_the_store(quick, small_spec, tmp_path):
    res = run_dispersions(quick, small_spec, cases=2, times=[50.0], slices=["max-q"],
                          executor=SerialExecutor(), nichols=OFF, out=tmp_path / "run")  # fmt: skip
    back = load_results(tmp_path / "run", nichols=False)
    flags = {s.slice_name: s.interpolated for s in back.slices}
    assert flags == {"max-q": False, "t=50s": True}
    assert back.get("t=50s").equals(res.get("t=50s"))
    assert res.summary()["slices"][1]["interpolated"] is True
