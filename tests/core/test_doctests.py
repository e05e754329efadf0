"""The Examples of the main entry points run as doctests, from the repository root (issue 21)."""

from __future__ import annotations

import doctest
import operator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

ENTRY_POINTS = (
    ("rocketlin.vehicle.loader", "load_vehicle"),
    ("rocketlin.loops.tvc", "tvc_loop"),
    ("rocketlin.analysis.margins", "stability_margins"),
    ("rocketlin.analysis.vehicle", "vehicle_margins"),
    ("rocketlin.report.writer", "write_report"),
    ("rocketlin.linsys", "LinearSystem"),
    ("rocketlin.frames", "Frame.axial_to_body"),
)


@pytest.mark.parametrize(("module", "name"), ENTRY_POINTS)
def test_examples(module, name, monkeypatch):
    import importlib

    monkeypatch.chdir(ROOT)
    obj = operator.attrgetter(name)(importlib.import_module(module))
    tests = doctest.DocTestFinder(recurse=False).find(obj, name, globs={})
    examples = [t for t in tests if t.examples]
    assert examples, f"{name} has no Examples section"
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for t in examples:
        runner.run(t)
    assert runner.failures == 0 and runner.tries >= 2, f"{name}: {runner.failures} failing examples"
