"""Shared fixtures: quick-start results (all slices) and a report of its first slice."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def quickstart():
    from rocketlin.vehicle import load_vehicle

    return load_vehicle(ROOT / "vehicles" / "quickstart.toml")


@pytest.fixture(scope="session")
def quick_results(quickstart):
    from rocketlin.analysis.vehicle import vehicle_margins

    return vehicle_margins(quickstart)


@pytest.fixture(scope="session")
def liftoff_report(tmp_path_factory, quickstart):
    """A full report (all formats) of the liftoff slice: pitch, yaw and a failing roll loop."""
    from rocketlin.analysis.vehicle import vehicle_margins
    from rocketlin.report import ReportSection, write_report

    results = vehicle_margins(
        quickstart, axes=("pitch", "yaw", "roll"), slices=quickstart.slices[:1]
    )
    section = ReportSection("Extra analysis", '<p id="extra-marker">extra section body</p>')
    out = tmp_path_factory.mktemp("reports") / "quickstart"
    files = write_report(quickstart, results, out, extra_sections=[section])
    return out, files, results
