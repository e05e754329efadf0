"""margins.json against its published JSON Schema; null for missing, integers for counts; CSV rule."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import pytest

jsonschema = pytest.importorskip("jsonschema")

from rocketlin.report.export import (  # noqa: E402
    CSV_COLUMNS,
    MARGINS_SCHEMA,
    margins_csv,
    margins_json,
    margins_schema,
)

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def heavy():
    from rocketlin.analysis.vehicle import vehicle_margins
    from rocketlin.vehicle import load_vehicle

    v = load_vehicle(ROOT / "vehicles" / "heavy_launcher.toml")
    return v, vehicle_margins(v)


def _strings(x):
    if isinstance(x, str):
        yield x
    elif isinstance(x, dict):
        for v in x.values():
            yield from _strings(v)
    elif isinstance(x, list):
        for v in x:
            yield from _strings(v)


def test_schema_is_a_valid_draft_2020_12_schema():
    assert MARGINS_SCHEMA.name == "margins.schema.json"
    jsonschema.Draft202012Validator.check_schema(margins_schema())


@pytest.mark.parametrize("which", ["quickstart", "heavy"])
def test_margins_json_validates_against_schema(which, quickstart, quick_results, heavy):
    vehicle, results = (quickstart, quick_results) if which == "quickstart" else heavy
    doc = json.loads(margins_json(vehicle, results))
    jsonschema.Draft202012Validator(margins_schema()).validate(doc)
    assert "nan" not in set(_strings(doc))  # missing values are null, never "nan"
    for r in doc["results"]:
        cert = r["report"]["certificate"]
        assert all(
            type(cert[k]) is int for k in ("encirclements", "eigen_unstable", "open_loop_unstable")
        )
        for v in r["report"]["verdicts"]:
            if v["unit"] == "-":
                assert type(v["value"]) is int and type(v["required"]) is int


def test_heavy_missing_delay_margins_are_null(heavy):
    vehicle, results = heavy
    doc = json.loads(margins_json(vehicle, results))
    for r, d in zip(results, doc["results"], strict=True):
        dm = r.report.delay_margin
        if math.isnan(dm):
            assert d["report"]["delay_margin"] is None
        elif math.isinf(dm):
            assert d["report"]["delay_margin"] == "inf"
        else:
            assert d["report"]["delay_margin"] == pytest.approx(dm)


def test_schema_rejects_nan_strings_and_float_counts(quickstart, quick_results):
    doc = json.loads(margins_json(quickstart, quick_results))
    validator = jsonschema.Draft202012Validator(margins_schema())
    bad = json.loads(json.dumps(doc))
    bad["results"][0]["report"]["delay_margin"] = "nan"
    assert not validator.is_valid(bad)
    bad = json.loads(json.dumps(doc))
    bad["results"][0]["n_states"] = 13.5
    assert not validator.is_valid(bad)
    # JSON Schema's "integer" accepts 13.0: the writer's ints are checked on the parsed types
    assert all(type(r["n_states"]) is int for r in doc["results"])


def test_csv_one_missing_value_rule_and_integer_counts(heavy):
    _, results = heavy
    rows = list(csv.DictReader(io.StringIO(margins_csv(results))))
    assert list(rows[0]) == list(CSV_COLUMNS)
    cells = [c for row in rows for c in row.values()]
    assert not any(c.lower() == "nan" for c in cells)
    for row, r in zip(rows, results, strict=True):
        assert row["unstable_poles_count"] == str(r.report.certificate.eigen_unstable)
        assert row["n_states"] == str(r.n_states)
        dm = r.report.delay_margin
        assert row["delay_margin_s"] == (
            "" if math.isnan(dm) else "inf" if math.isinf(dm) else repr(dm)
        )
