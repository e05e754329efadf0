"""Case designs: seeded reproducibility, independence from the case count, LHS strata, corners."""

from __future__ import annotations

import itertools

import numpy as np

from rocketlin.dispersions import case_design, spec_from_dict
from rocketlin.dispersions.sampling import unit_design

from .conftest import small_table


def _spec(**over):
    return spec_from_dict(small_table(**over), source="t", default_units="SI")


def test_same_seed_same_cases_other_seed_other_cases(quick):
    ts = quick.slices[1]
    a = case_design(_spec(), quick, ts, cases=30)
    b = case_design(_spec(), quick, ts, cases=30)
    c = case_design(_spec(seed=8), quick, ts, cases=30)
    np.testing.assert_array_equal(a.draws, b.draws)
    continuous = [j for j, n in enumerate(a.column_names) if n != "act"]  # "act" is discrete
    assert not np.any(a.draws[:, continuous] == c.draws[:, continuous])
    assert a.draws.shape == (30, len(a.columns))


def test_a_random_case_does_not_depend_on_the_number_of_cases_or_later_parameters(quick):
    ts = quick.slices[1]
    small = case_design(_spec(), quick, ts, cases=7)
    big = case_design(_spec(), quick, ts, cases=40)
    np.testing.assert_array_equal(big.draws[:7], small.draws)
    table = small_table()
    table["parameters"] = table["parameters"] + [
        {
            "name": "extra",
            "target": "mode.damping",
            "distribution": "uniform",
            "low": 0.5,
            "high": 2,
        }
    ]
    more = case_design(spec_from_dict(table, default_units="SI"), quick, ts, cases=40)
    n = len(big.columns)
    np.testing.assert_array_equal(more.draws[:, :n], big.draws)


def test_slices_with_the_same_items_draw_the_same_values(heavy):
    vehicle, spec = heavy
    a = case_design(spec, vehicle, vehicle.slices[0], cases=5)
    b = case_design(spec, vehicle, vehicle.slices[3], cases=5)
    assert a.column_names == b.column_names
    np.testing.assert_array_equal(a.draws, b.draws)


def test_draws_stay_in_their_supports(quick):
    d = case_design(_spec(), quick, quick.slices[1], cases=500)
    col = {c: j for j, c in enumerate(d.column_names)}
    thrust = d.draws[:, col["thrust"]]
    assert np.all((thrust >= 0.95) & (thrust <= 1.05))
    assert set(np.unique(d.draws[:, col["act"]])) <= {0.8, 1.0, 1.2}
    delay = d.draws[:, col["delay"]]
    assert np.all((delay >= 0.0) & (delay <= 0.01))


def test_latin_hypercube_puts_one_case_in_each_stratum(quick):
    spec = _spec(sampling="lhs")
    ts = quick.slices[1]
    d = case_design(spec, quick, ts, cases=50)
    u = unit_design(d.columns, 50, sampling="lhs", seed=spec.seed)
    for j in range(u.shape[1]):
        np.testing.assert_array_equal(np.sort(np.floor(u[:, j] * 50)), np.arange(50))
    bend = d.column_names.index("bend[bend1.pitch]")
    np.testing.assert_allclose(d.draws[:, bend], 0.9 + 0.2 * u[:, bend], rtol=1e-15)
    np.testing.assert_array_equal(case_design(spec, quick, ts, cases=50).draws, d.draws)


def test_corners_combine_the_extremes_and_hold_the_rest_at_the_median(quick):
    spec = _spec(sampling="corners", corners=["thrust", "delay"])
    d = case_design(spec, quick, quick.slices[1], cases=999)
    assert d.n_cases == 4
    col = {c: j for j, c in enumerate(d.column_names)}
    combos = [(d.draws[i, col["thrust"]], d.draws[i, col["delay"]]) for i in range(4)]
    assert combos == list(itertools.product((0.95, 1.05), (0.0, 0.01)))
    assert np.all(d.draws[:, col["mu"]] == 1.0)  # normal median = mean
    assert np.all(d.draws[:, col["act"]] == 1.0)  # discrete median
    assert np.all(d.draws[:, col["bend[bend1.pitch]"]] == 1.0)
