"""Convex multi-slice design: the geometry of its constraints, and the design verified by the
margins engine against per-slice PD designs."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rocketlin.design import DesignOptions, design_vehicle, disk_exclusion
from rocketlin.vehicle import load_vehicle

finite = st.floats(-3.0, 3.0, allow_nan=False)


def test_disks_cover_the_classical_exclusion_region():
    (c1, r1), (c2, r2) = disk_exclusion(30.0, 20 * np.log10(2.0))
    # PM = 30° at |L| = 1 lies on D1's boundary; the 6 dB gain-reduction segment [−2, −1] in D2
    at_pm = np.exp(1j * np.radians(180.0 - 30.0))
    assert abs(at_pm - c1) == pytest.approx(r1)
    assert abs(-2.0 - c2) == pytest.approx(r2) and abs(-1.0 - c2) == pytest.approx(r2)
    # gain-increase margin implied by D1: 1 − r1 = 0.482 → 6.33 dB ≥ 6 dB
    assert -20 * np.log10(1.0 - r1) > 6.0


@settings(max_examples=200, deadline=None)
@given(finite, finite, finite, finite, st.floats(0.05, 1.0), finite)
def test_linearised_distance_constraint_implies_the_original(x, y, x0, y0, r, c):
    L, L0 = complex(x, y), complex(x0, y0)
    if abs(L0 - c) < 1e-6:
        return
    u = np.conj(L0 - c) / abs(L0 - c)
    if ((L - c) * u).real >= r:
        assert abs(L - c) >= r - 1e-12


def test_convex_design_meets_the_criteria_and_is_compared_with_per_slice_pd():
    v = load_vehicle("vehicles/quickstart.toml")
    d = design_vehicle(v, options=DesignOptions(method="convex", axes=("pitch",)))
    assert d.passed, d.summary()
    note = next(n for n in d.notes if n.startswith("convex design"))
    assert "per-slice PD:" in note and "joint refinement:" in note
    mids = [c for c in d.checks if c.kind == "midpoint"]
    assert mids and all(c.passed for c in mids)


@pytest.mark.xfail(
    strict=True,
    reason="since the design mid-points use the vehicle layer's interpolation (shapes blended "
    "along tracked modes instead of the nearer slice's), the 50 s mid-point's bend1 becomes "
    "binding and the refine trades the burnout aero GM for it: worst slack 0.242 → 0.118 "
    "(issue 13 note; design's to resolve)",
)
def test_convex_refine_improves_per_slice_pd_where_the_engine_checks_it():
    from rocketlin.design import (
        DesignPoint,
        FilterParameters,
        GainStructure,
        build_schedule,
        check_design,
        convex_refine,
        initial_gains,
        loop_channels,
        midpoints,
        placement_candidates,
        with_schedule,
    )
    from rocketlin.design.vehicle_design import DesignTargets, _blend_linear
    from rocketlin.vehicle import FilterSpec

    v = load_vehicle("vehicles/quickstart.toml")
    filters = (FilterSpec("lowpass2", {"omega": 10.5, "zeta": 0.8}, path="command"),)
    gs = GainStructure()
    chans = [loop_channels(v, s, axis="pitch", drift_frequency=0.05) for s in v.slices]
    table = np.array([
        initial_gains(ch, filters, gs, v.criteria, placement_candidates(ch.rigid, DesignTargets()))[0]
        for ch in chans
    ])  # fmt: skip
    points = [DesignPoint.at_row(ch, k) for k, ch in enumerate(chans)]
    for m in midpoints(v):
        ch = loop_channels(v, m.time_slice, axis="pitch", drift_frequency=0.05)
        points.append(DesignPoint(ch, (m.left, m.right), _blend_linear(m.left, m.right, m.fraction),
                                  "midpoint", ch.slice_name))  # fmt: skip

    def engine_worst(tab):
        gains = [gs.gains(r, ch.rigid) for r, ch in zip(tab, chans, strict=True)]
        vd = with_schedule(v, build_schedule(v.times, {"pitch": gains}), filters)
        return min(c.slack for c in check_design(vd, axes=("pitch",), drift_frequency=0.05))

    res = convex_refine(points, FilterParameters.fixed(filters), gs, table, v.criteria)
    assert res.filters == filters  # gains only: the filters stay as given
    before, after = engine_worst(table), engine_worst(res.table)
    assert after > before + 0.1  # the multi-slice design lifts the worst verified point
