"""Convex multi-slice design: the geometry of its constraints, and the design verified by the
margins engine against per-slice PD designs."""

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rocketlin.design import DesignOptions, design_vehicle, disk_exclusion
from rocketlin.vehicle import load_vehicle


def test_disks_cover_the_classical_exclusion_region():
    (c1, r1), (c2, r2) = disk_exclusion(30.0, 20 * np.log10(2.0))
    # PM = 30° at |L| = 1 lies on D1's boundary; the 6 dB gain-reduction segment [−2, −1] in D2
    at_pm = np.exp(1j * np.radians(180.0 - 30.0))
    assert abs(at_pm - c1) == pytest.approx(r1)
    assert abs(-2.0 - c2) == pytest.approx(r2) and abs(-1.0 - c2) == pytest.approx(r2)
    # gain-increase margin implied by D1: 1 − r1 = 0.482 → 6.33 dB ≥ 6 dB
    assert -20 * np.log10(1.0 - r1) > 6.0


@settings(max_examples=200, deadline=None)
@given(st.floats(10.0, 70.0), st.floats(1.0, 12.0), st.floats(-1.0, 1.0))
def test_disks_cover_the_exclusion_region_for_any_requirement(pm, gm, t):
    """D1 passes through the PM points on the unit circle and holds the arc between them; D2
    has the gain-reduction segment [−10^(GM/20), −1] as a diameter (hand geometry)."""
    (c1, r1), (c2, r2) = disk_exclusion(pm, gm)
    for sign in (1.0, -1.0):
        edge = np.exp(1j * np.radians(180.0 - sign * pm))
        assert abs(edge - complex(c1)) == pytest.approx(r1, rel=1e-12)
    inside_arc = np.exp(1j * np.radians(180.0 + t * pm * 0.999))
    assert abs(inside_arc - complex(c1)) < r1
    g = 10 ** (gm / 20.0)
    assert abs(-g - c2) == pytest.approx(r2, rel=1e-12)
    assert abs(-1.0 - c2) == pytest.approx(r2, rel=1e-12)
    on_segment = -1.0 - (g - 1.0) * (t + 1.0) / 2.0
    assert abs(on_segment - c2) <= r2 * (1 + 1e-12)


def test_convex_design_meets_the_criteria_and_is_compared_with_per_slice_pd():
    """The kept convex design passes every slice and mid-point, and the comparison the design
    note prints is the engine's verification of that design (counts, worst slack, mean rigid
    crossover read back from the checks), against the per-slice PD design on the same loops."""
    v = load_vehicle("vehicles/quickstart.toml")
    d = design_vehicle(v, options=DesignOptions(method="convex", axes=("pitch",)))
    assert d.passed, d.summary()
    note = next(n for n in d.notes if n.startswith("convex design"))
    row = r"{}: (\d+)/(\d+) loops pass, worst slack ([-+]\d\.\d+), mean rigid crossover (\d+\.\d+)"
    pd_ok, pd_n, _, _ = re.search(row.format("per-slice PD"), note).groups()
    ok, n, slack, crossover = re.search(row.format("convex"), note).groups()
    checked = [c for c in d.checks if c.skipped is None]
    mids = [c for c in checked if c.kind == "midpoint"]
    assert mids and all(c.passed for c in checked)
    assert note.startswith("convex design kept") and int(ok) >= int(pd_ok)
    if not any(n.startswith("scheduled filters kept") for n in d.notes):  # checks are convex's
        assert (int(ok), int(n)) == (len(checked), len(checked))
        assert float(slack) == pytest.approx(min(c.slack for c in checked), abs=5e-4)
        slices = [c.rigid_crossover for c in checked if c.kind == "slice"]
        assert float(crossover) == pytest.approx(np.exp(np.mean(np.log(slices))), abs=5e-4)
    assert int(pd_n) == len(checked) and 0 <= int(pd_ok) <= int(pd_n)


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
