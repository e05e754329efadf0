"""The drift gains (kv, kpos, kvel) reach what the engineer reads: the loop facts of the HTML and
PDF reports, margins.json (valid against its schema) and the gain-schedule figure."""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path

import pytest

from rocketlin.analysis.vehicle import slice_margins
from rocketlin.report.export import margins_json, margins_schema
from rocketlin.report.views import loop_facts
from rocketlin.vehicle import vehicle_from_dict

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def example():
    """The README's example vehicle: navigation "ins", pitch kvel = 0.001 rad/(m/s) (SI file)."""
    text = (ROOT / "vehicles" / "README.md").read_text(encoding="utf-8")
    doc = tomllib.loads(re.findall(r"^```toml\n(.*?)^```", text, flags=re.S | re.M)[0])
    doc["controller"]["pitch"]["kpos"] = 2e-5
    return vehicle_from_dict(doc, source="example.toml")


def test_loop_facts_list_the_drift_gains_only_where_they_are_flown(example):
    s = example.slices[0]
    pitch = dict(loop_facts(slice_margins(example, s, axis="pitch").loop))["gains"]
    assert pitch == (
        "kp 1.5 rad/rad, kd 0.6 s, ki 0 1/s, ka 0 rad/(m/s²);"
        " drift kv 0 rad/(m/s), kpos 2e-05 rad/m, kvel 0.001 rad/(m/s)"
    )
    yaw = dict(loop_facts(slice_margins(example, s, axis="yaw").loop))["gains"]
    assert yaw == "kp 1.5 rad/rad, kd 0.6 s, ki 0 1/s, ka 0 rad/(m/s²)"


def test_margins_json_lists_the_drift_gains_and_validates(example):
    jsonschema = pytest.importorskip("jsonschema")
    results = [slice_margins(example, s, axis="pitch") for s in example.slices]
    doc = json.loads(margins_json(example, results))
    jsonschema.Draft202012Validator(margins_schema()).validate(doc)
    gains = doc["results"][0]["gains"]
    assert (gains["kv"], gains["kpos"], gains["kvel"]) == (0.0, 2e-5, 1e-3)
    props = margins_schema()["$defs"]["result"]["properties"]["gains"]["properties"]
    assert {"kv", "kpos", "kvel"} <= set(props)


def test_schedule_figure_draws_a_panel_per_flown_drift_gain(example):
    pytest.importorskip("matplotlib")
    from rocketlin.report.figures import schedule_figure

    fig = schedule_figure(example, ["pitch", "yaw"])
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["kp [rad/rad]", "kd [s]", "kpos [rad/m]", "kvel [rad/(m/s)]"]
