"""Statistics definitions on hand-made records: stable-only margins, fractions over all cases."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from rocketlin.dispersions import DispersionResults
from rocketlin.dispersions.results import slice_from_records
from rocketlin.errors import RocketlinError

ENTRY = {"vehicle": "v", "slice": "max-q", "t": 80.0, "axis": "pitch", "sampling": "random",
         "seed": 1, "columns": ["a", "b[x]"]}  # fmt: skip

# case: (status, stable, rigid PM, PM verdict, aero GM, bend1 kind, bend1 margin, bend1 verdict)
ROWS = [
    ("ok", True, 40.0, True, math.inf, "gain", 8.0, True),
    ("ok", True, 25.0, True, 12.0, "gain", 2.0, False),
    ("ok", False, 50.0, False, 9.0, "phase", 60.0, False),  # unstable: descriptive only
    ("ok", True, 35.0, True, 7.0, "phase", 45.0, True),
    ("ok", True, 18.0, False, 15.0, "gain", 5.0, True),
    ("error", False, None, False, None, None, None, False),
    ("ok", True, 25.0, True, math.inf, "phase", 10.0, False),
    ("ok", True, math.nan, False, 11.0, "gain", 6.0, True),  # no rigid crossover found
]


def _records():
    out = []
    for i, (status, stable, pm, pm_ok, aero, kind, margin, mode_ok) in enumerate(ROWS):
        rec = {"case": i, "draws": [1.0 + i, -float(i)], "status": status,
               "error": None if status == "ok" else "ModelError: boom", "stable": stable,
               "passed": False, "unstable_poles": 0 if stable else (2 if status == "ok" else -1),
               "metrics": {}, "verdicts": {}, "required": {}, "stabilisation": {}}  # fmt: skip
        if status == "ok":
            rec["metrics"] = {
                "rigid_phase_margin_deg": pm,
                "aero_gain_margin_db": aero,
                "bend1.pitch.gain_margin_db": margin if kind == "gain" else math.nan,
                "bend1.pitch.phase_margin_deg": margin if kind == "phase" else math.nan,
            }
            rec["verdicts"] = {"rigid_phase_margin": pm_ok, "aero_gain_margin": stable,
                               "bend1.pitch": mode_ok}  # fmt: skip
            rec["required"] = {"rigid_phase_margin_deg": 20.0, "aero_gain_margin_db": 3.0,
                               f"bend1.pitch.{'gain_margin_db' if kind == 'gain' else 'phase_margin_deg'}":
                               3.0 if kind == "gain" else 20.0}  # fmt: skip
        out.append(rec)
    nominal = dict(out[0], case=-1)
    return [out[3], nominal, *out[:3], *out[4:]]  # any order


@pytest.fixture()
def sd():
    return slice_from_records(ENTRY, _records())


def _quantile(sorted_values, p):
    """Empirical quantile without interpolation: the smallest x_(k) with k/n ≥ p/100."""
    n = len(sorted_values)
    k = max(1, math.ceil(p / 100 * n - 1e-12))
    return sorted_values[k - 1]


def test_counts_and_case_lists(sd):
    assert sd.n_cases == 8 and list(sd.cases) == list(range(8))
    assert sd.fraction_stable == 6 / 8
    assert list(sd.unstable_cases) == [2] and list(sd.failed_cases) == [5]
    assert sd.nominal["case"] == -1
    assert sd.case_draws(4) == {"a": 5.0, "b[x]": -4.0}
    with pytest.raises(RocketlinError, match="no case 9"):
        sd.case_draws(9)


def test_margin_statistics_are_over_stable_cases_and_meeting_over_all(sd):
    st = sd.metric_statistics("rigid_phase_margin_deg", percentiles=(1, 5, 50, 95, 99), worst=3)
    stable_defined = sorted(r[2] for r in ROWS if r[0] == "ok" and r[1] and not math.isnan(r[2]))
    assert st.n_stable == 6 and st.n_values == len(stable_defined) == 5
    assert st.minimum == stable_defined[0] == 18.0
    for p in (1, 5, 50, 95, 99):
        assert st.percentiles[float(p)] == _quantile(stable_defined, p)
    assert st.mean == pytest.approx(np.mean(stable_defined))
    assert st.fraction_meeting == sum(r[3] for r in ROWS) / 8
    assert st.required == 20.0 and st.unit == "deg" and st.criterion == "rigid_phase_margin"
    assert [w.case for w in st.worst] == [4, 1, 6]  # ties: lower case first
    assert st.worst[0].draws == {"a": 5.0, "b[x]": -4.0}


def test_infinite_margins_count_as_values_but_not_in_the_mean(sd):
    st = sd.metric_statistics("aero_gain_margin_db", percentiles=(50, 99))
    stable = sorted(r[4] for r in ROWS if r[0] == "ok" and r[1])
    assert st.minimum == 7.0 and st.n_values == 6
    assert st.percentiles[50.0] == _quantile(stable, 50) and st.percentiles[99.0] == math.inf
    assert st.mean == pytest.approx(np.mean([v for v in stable if math.isfinite(v)]))


def test_mode_margins_split_by_stabilisation_share_the_mode_verdict(sd):
    g = sd.metric_statistics("bend1.pitch.gain_margin_db")
    p = sd.metric_statistics("bend1.pitch.phase_margin_deg")
    gains = [r[6] for r in ROWS if r[0] == "ok" and r[1] and r[5] == "gain"]
    phases = [r[6] for r in ROWS if r[0] == "ok" and r[1] and r[5] == "phase"]
    assert (g.n_values, g.minimum, g.required) == (len(gains), min(gains), 3.0)
    assert (p.n_values, p.minimum, p.required) == (len(phases), min(phases), 20.0)
    assert g.fraction_meeting == p.fraction_meeting == sum(r[7] for r in ROWS) / 8
    assert g.criterion == "bend1.pitch"


def test_values_hide_unstable_and_failed_cases_unless_asked(sd):
    v = sd.values("rigid_phase_margin_deg")
    assert math.isnan(v[2]) and math.isnan(v[5])
    assert sd.values("rigid_phase_margin_deg", stable_only=False)[2] == 50.0
    with pytest.raises(RocketlinError, match="no metric"):
        sd.values("nope")


def test_summary_is_plain_json_and_results_lookup(sd):
    text = json.dumps(sd.summary(), allow_nan=True)
    assert '"rigid_phase_margin_deg"' in text
    res = DispersionResults(vehicle="v", slices=(sd,), spec=None, n_cases=8)
    assert res.get("max-q", "pitch") is sd
    with pytest.raises(RocketlinError, match="no results"):
        res.get("max-q", "yaw")
    assert sd.equals(slice_from_records(ENTRY, _records()))
    other = _records()
    other[2]["metrics"]["rigid_phase_margin_deg"] = 41.0
    assert not sd.equals(slice_from_records(ENTRY, other))
