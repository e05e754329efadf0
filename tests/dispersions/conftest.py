"""Shared fixtures of the dispersion tests: the example vehicles and small specifications."""

from __future__ import annotations

from pathlib import Path

import pytest

from rocketlin.dispersions import load_vehicle_with_dispersions, spec_from_dict
from rocketlin.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ROOT / "vehicles" / "heavy_launcher.toml"
QUICK = ROOT / "vehicles" / "quickstart.toml"


@pytest.fixture(scope="session")
def heavy():
    """(Vehicle, DispersionSpec) of the heavy launcher with its example specification."""
    return load_vehicle_with_dispersions(HEAVY)


@pytest.fixture(scope="session")
def quick():
    """The quickstart vehicle (SI, one engine, one tank, 2 modes per plane)."""
    return load_vehicle(QUICK)


def small_table(**over):
    """A [dispersions] table with one parameter of several kinds."""
    table = {
        "seed": 7,
        "cases": 20,
        "parameters": [
            {"name": "bend", "target": "mode.frequency", "modes": ["bend*"],
             "distribution": "uniform", "low": 0.9, "high": 1.1},
            {"name": "mu", "target": "aero.n_alpha", "distribution": "normal", "mean": 1.0, "std": 0.1},
            {"name": "thrust", "target": "thrust", "shared": True,
             "distribution": "truncnormal", "mean": 1.0, "std": 0.03, "low": 0.95, "high": 1.05},
            {"name": "slosh", "target": "slosh.frequency", "distribution": "uniform",
             "low": 0.9, "high": 1.1},
            {"name": "act", "target": "actuator.bandwidth", "distribution": "discrete",
             "values": [0.8, 1.0, 1.2], "weights": [0.25, 0.5, 0.25]},
            {"name": "delay", "target": "delay", "apply": "offset", "distribution": "uniform",
             "low": 0.0, "high": 0.01},
        ],
    }  # fmt: skip
    table.update(over)
    return table


@pytest.fixture(scope="session")
def small_spec():
    """A six-parameter random specification (seed 7), SI offsets."""
    return spec_from_dict(small_table(), source="small", default_units="SI")
