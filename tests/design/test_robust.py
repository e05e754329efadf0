"""Robust design over dispersions: dispersed design points and the cases they come from."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rocketlin.design import DesignPoint, FilterParameters, GainStructure, loop_channels, refine
from rocketlin.dispersions import design_cases, load_vehicle_with_dispersions

QUICKSTART = Path(__file__).resolve().parents[2] / "vehicles" / "quickstart.toml"


@pytest.fixture(scope="module")
def vehicle_and_spec():
    return load_vehicle_with_dispersions(QUICKSTART)


def test_design_cases_are_fresh_and_reproducible(vehicle_and_spec):
    v, spec = vehicle_and_spec
    a = design_cases(v, spec, cases=5)
    b = design_cases(v, spec, cases=5)
    c = design_cases(v, spec, cases=5, seed=spec.seed)
    assert set(a) == {0, 1, 2} and all(len(a[k]) == 5 for k in a)
    f = [ts.modes.frequencies[0] for _, ts in a[1]]
    assert f == [ts.modes.frequencies[0] for _, ts in b[1]]  # same seed, same cases
    assert f != [ts.modes.frequencies[0] for _, ts in c[1]]  # not the Monte Carlo's own seed
    nominal = v.slices[1].modes.frequencies[0]
    assert all(0.9 * nominal <= x <= 1.1 * nominal for x in f)  # bend_freq ±10 % (the spec)
    assert len(set(f)) == 5


def test_dispersed_points_are_judged_against_the_dispersed_criteria(vehicle_and_spec):
    v, spec = vehicle_and_spec
    (vc, tsc), *_ = design_cases(v, spec, cases=1)[1]
    ch_nom = loop_channels(v, v.slices[1], axis="pitch", drift_frequency=0.05)
    ch_dis = loop_channels(vc, tsc, axis="pitch", drift_frequency=0.05)
    points = [DesignPoint.at_row(ch_nom, 0),
              DesignPoint(ch_dis, (0,), lambda t: t[0], "dispersed", "dispersed")]  # fmt: skip
    g = v.controller.schedule.gains["pitch"]
    table = np.array([[g["kp"][1], g["kd"][1]]])
    res = refine(points, FilterParameters.fixed(v.controller.filters), GainStructure(("kp", "kd")),
                 table, v.criteria, objective="margin", max_iterations=1)  # fmt: skip
    req = {
        p: {x.name: x.required for x in m.verdicts} for p, m in zip("nd", res.margins, strict=True)
    }
    crit = v.criteria
    assert req["n"]["rigid_phase_margin"] == crit.phase_margin_deg == 30.0
    assert req["d"]["rigid_phase_margin"] == crit.dispersed_phase_margin_deg == 20.0
    assert req["d"]["rigid_gain_margin"] == crit.dispersed_gain_margin_db == 3.0
    # the phase's crossover floor is a nominal requirement only
    assert "rigid_crossover" in req["n"] and "rigid_crossover" not in req["d"]
