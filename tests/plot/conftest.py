"""Shared fixtures: the quick-start vehicle's liftoff pitch loop and its margins."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def quickstart():
    from rocketlin.vehicle import load_vehicle

    return load_vehicle(ROOT / "vehicles" / "quickstart.toml")


@pytest.fixture(scope="session")
def liftoff_pitch(quickstart):
    """(vehicle, slice, TVCLoop, SliceMargins, LoopModes) of the quick-start liftoff pitch loop."""
    from rocketlin.analysis.vehicle import loop_modes, slice_margins
    from rocketlin.loops import tvc_loop

    s = quickstart.slices[0]
    return (quickstart, s, tvc_loop(quickstart, s, axis="pitch"),
            slice_margins(quickstart, s, axis="pitch"), loop_modes(s, "pitch"))  # fmt: skip
