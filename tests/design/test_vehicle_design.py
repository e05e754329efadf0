"""design_vehicle end to end on the quickstart vehicle (fast) and the heavy launcher (slow)."""

import dataclasses

import numpy as np
import pytest

from rocketlin.design import (
    DesignOptions,
    DesignTargets,
    check_design,
    design_vehicle,
    smooth_design,
    write_design,
)
from rocketlin.errors import ModelError
from rocketlin.vehicle import Criteria, load_vehicle


@pytest.fixture(scope="module")
def quick_design():
    v = load_vehicle("vehicles/quickstart.toml")
    return design_vehicle(v, options=DesignOptions(axes=("pitch",)))


def test_quickstart_design_meets_every_criterion_at_slices_and_midpoints(quick_design):
    d = quick_design
    assert d.passed, d.summary()
    kinds = {c.kind for c in d.checks}
    assert kinds == {"slice", "midpoint"}
    assert np.array_equal(d.schedule.times, d.vehicle.times)
    assert all(c.stable for c in d.checks)
    floor = d.vehicle.criteria.min_crossover_at
    assert d.vehicle.criteria.min_crossover  # the quick start asks for a minimum crossover
    assert all(c.rigid_crossover >= floor(c.t) for c in d.checks), d.summary()
    text = d.summary()
    assert "all criteria met" in text and "binding" in text


def test_written_design_verifies_again_after_loading(quick_design, tmp_path):
    out = write_design("vehicles/quickstart.toml", quick_design.vehicle, tmp_path / "q.toml")
    back = load_vehicle(out)
    checks = check_design(
        back, axes=("pitch",), drift_frequency=quick_design.options.drift_frequency
    )
    assert all(c.passed for c in checks)


def test_smoothed_schedule_is_reverified(quick_design):
    s = smooth_design(quick_design, band=0.1)
    assert s.passed
    for axis, row in s.schedule.gains.items():
        for name, values in row.items():
            ref = np.asarray(quick_design.schedule.gains[axis][name])
            assert np.all(np.abs(np.asarray(values) / ref - 1) <= 0.1 + 1e-6)


def test_unreachable_criteria_give_the_closest_design_and_its_binding_margin():
    v = load_vehicle("vehicles/quickstart.toml")
    v = dataclasses.replace(v, criteria=Criteria(phase_margin_deg=75.0))
    d = design_vehicle(v, options=DesignOptions(axes=("pitch",), per_interval=0, rounds=1))
    assert not d.passed and not d.feasible
    assert any("infeasible" in n for n in d.notes)
    b = d.binding
    assert b is not None and b.slack < 0 and b.binding
    assert all(c.stable for c in d.checks)  # the closest design is still a stable design


def test_options_are_validated():
    with pytest.raises(ModelError, match="method"):
        DesignOptions(method="lqr")
    v = load_vehicle("vehicles/quickstart.toml")
    with pytest.raises(ModelError, match="accelerometer"):
        design_vehicle(v, options=DesignOptions(variant="drift_minimum", axes=("pitch",)))
    with pytest.raises(ModelError, match="omega_c"):
        design_vehicle(
            v, options=DesignOptions(axes=("pitch",), targets=DesignTargets(omega_c=-1.0))
        )


@pytest.mark.slow
def test_heavy_launcher_design_meets_every_criterion_at_slices_and_midpoints():
    d = design_vehicle(load_vehicle("vehicles/heavy_launcher.toml"))
    assert d.passed, d.summary()
    verified = [c for c in d.checks if c.skipped is None]
    assert len(verified) == 2 * (7 + 5)  # 7 slices, 5 mid-points with a plant, two axes
    assert sum(c.skipped is not None for c in d.checks) == 2  # staging: no plant in between


def test_pchip_schedule_is_verified_where_it_interpolates():
    v = load_vehicle("vehicles/quickstart.toml")
    d = design_vehicle(v, options=DesignOptions(axes=("pitch",), interpolation="pchip"))
    assert d.schedule.interpolation == "pchip"
    assert d.passed, d.summary()
    assert any(c.kind == "midpoint" and c.passed for c in d.checks)
