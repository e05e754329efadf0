"""Example vehicles regenerated with extra slices solved from the beam FEM at interior times.

The generators (``vehicles/make_*.py``) build every slice from a beam FEM at the time asked
for; adding interior times gives the *truth* there, to compare with the slice interpolated from
the delivered neighbours. The committed controller is put back so the loops are the report's.
"""

from __future__ import annotations

import importlib.util
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from rocketlin.frames import Frame
from rocketlin.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]
HEAVY_TRUTH = (15.0, 30.0, 64.0, 66.0, 77.0, 80.5, 110.0, 125.0, 300.0)
QUICK_TRUTH = (10.0, 18.0, 50.0, 55.0, 60.0)


def _module(name: str):
    spec = importlib.util.spec_from_file_location(
        f"_{name}_truth", ROOT / "vehicles" / f"{name}.py"
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # the script's dataclasses need their module registered
    try:
        spec.loader.exec_module(mod)
    finally:
        del sys.modules[spec.name]
    return mod


def _split(vehicle, committed, truth_times):
    delivered = tuple(
        s for s in vehicle.slices if not any(abs(s.t - t) < 1e-9 for t in truth_times)
    )
    truth = tuple(s for s in vehicle.slices if any(abs(s.t - t) < 1e-9 for t in truth_times))
    v = replace(vehicle, slices=delivered, controller=committed.controller,
                criteria=committed.criteria)  # fmt: skip
    return v, {s.t: s for s in truth}


def heavy_with_truth(folder: Path):
    """(vehicle with the committed slice times and the preliminary controller, {t: FEM slice
    at t}). The stated tolerances of test_flight were measured with the preliminary law (one
    low-pass); the designed law's scheduled bend1/bend2 notches make the notched modes' margins
    more sensitive to the interpolated frequency (80.5 s: bend1 0.52 dB against the FEM's)."""
    gen = _module("make_heavy_launcher")
    original = gen.choose_slice_times
    gen.choose_slice_times = lambda traj: sorted(
        original(traj) + [(f"truth{t:g}", t) for t in HEAVY_TRUTH], key=lambda x: x[1]
    )
    path = gen.build(Path(folder) / "heavy.toml", units="SI", frame=Frame())
    committed = load_vehicle(ROOT / "vehicles" / "heavy_launcher_preliminary.toml")
    return _split(load_vehicle(path), committed, HEAVY_TRUTH)


def quickstart_with_truth(folder: Path):
    """The quick start likewise; its flight conditions are stated per slice (not integrated),
    so the interior ones are the linear blend of the stated ones and the comparison isolates
    the FEM (modes, mass, slosh)."""
    gen = _module("make_quickstart")
    rows = list(gen.SLICES)
    times = np.array([r[1] for r in rows])
    extra = []
    for t in QUICK_TRUTH:
        k = int(np.searchsorted(times, t)) - 1
        w = (t - times[k]) / (times[k + 1] - times[k])
        a, b = rows[k], rows[k + 1]
        extra.append(
            (f"truth{t:g}", t, *[(1 - w) * x + w * y for x, y in zip(a[2:], b[2:], strict=True)])
        )
    gen.SLICES = sorted(rows + extra, key=lambda r: r[1])
    path = gen.build(Path(folder) / "quick.toml")
    committed = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    return _split(load_vehicle(path), committed, QUICK_TRUTH)
