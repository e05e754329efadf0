"""Every actuator model the loader accepts gives an analysable loop on both example vehicles;
the first-order and ideal models drive the prescribed-motion plant exactly (δ̇, δ̈ folded)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from rocketlin.analysis import stability_margins
from rocketlin.blocks import actuator, control_law
from rocketlin.errors import VehicleDataError
from rocketlin.linsys import LinearSystem
from rocketlin.loops import tvc_loop
from rocketlin.plant import fold_derivative_inputs
from rocketlin.vehicle import vehicle_from_dict
from rocketlin.vehicle.model import ACTUATOR_MODELS

ROOT = Path(__file__).resolve().parents[2]
EXTRA = {
    "third_order": {"pole": 200.0},
    "hydraulic": {"hydraulic": {"servo_bandwidth": 300.0, "oil_stiffness": 2.0e8}},
}


def _doc(name: str, model: str, *, massless: bool = False) -> dict:
    path = ROOT / "vehicles" / f"{name}.toml"
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    act = doc.setdefault("actuator", {})
    act["model"] = model
    act.update(EXTRA.get(model, {}))
    if massless:
        for e in doc["engines"]:
            e.update(mass=0.0, cg_offset=0.0, inertia_gimbal=0.0)
    return doc


def _load(doc: dict, name: str):
    return vehicle_from_dict(doc, source=f"{name}.toml", base_dir=ROOT / "vehicles")


def _analysable(vehicle, k: int, axis: str) -> None:
    loop = tvc_loop(vehicle, vehicle.slices[k], axis=axis)
    report = stability_margins(loop.system, delay=loop.delay)
    assert report.crossings.gain, "a TVC loop has a rigid-body gain crossover"
    w = np.array([c.frequency for c in report.crossings.gain + report.crossings.phase])
    assert np.all(np.isfinite(w)) and np.all(w > 0)
    # the certificate's two methods agreed (it raises otherwise); its verdict is a bool
    assert report.stable in (True, False)


@pytest.mark.parametrize("model", ACTUATOR_MODELS)
@pytest.mark.parametrize(("name", "k"), [("quickstart", 1), ("heavy_launcher", 3)])
def test_every_accepted_actuator_model_gives_an_analysable_loop(model, name, k):
    try:
        vehicle = _load(_doc(name, model), name)
    except VehicleDataError as exc:
        # the one model refused on engines with inertia, with the conflict and the fix named
        assert model == "ideal"
        assert "mass = 0" in str(exc) and "tail-wags-dog" in str(exc)
        vehicle = _load(_doc(name, model, massless=True), name)
    for axis in ("pitch", "yaw"):
        _analysable(vehicle, k, axis)


def _resp(sys, omega, outputs, inputs):
    g = sys.frequency_response(omega)
    return g[:, [sys.output_index(o) for o in outputs]][:, :, [sys.input_index(i) for i in inputs]]


@pytest.mark.parametrize(("model", "massless"), [("first_order", False), ("ideal", True)])
def test_folded_plant_loop_equals_hand_product_with_the_engine_derivatives(model, massless):
    """L = −K·(P_δ + s·P_δ̇ + s²·P_δ̈)·A·e^{−sτ}, A = ω_a/(s + ω_a) or 1."""
    v = _load(_doc("quickstart", model, massless=massless), "quickstart")
    s = v.slices[1]
    loop = tvc_loop(v, s, axis="pitch")
    omega = np.logspace(-2, 2.5, 200)
    jw = 1j * omega
    plant = loop.plant.system
    law = control_law(v.controller, "pitch", t=s.t, gains=loop.gains)
    outs = list(law.inputs)
    base = "tvc.pitch.delta"
    p_tot = sum(
        _resp(plant, omega, outs, [base + sfx])[:, :, 0] * jw[:, None] ** n
        for n, sfx in enumerate(("", "_dot", "_ddot"))
    )
    a = v.actuator.bandwidth / (jw + v.actuator.bandwidth) if model == "first_order" else 1.0
    kk = _resp(law, omega, ["cmd.pitch"], outs)[:, 0, :]
    hand = -np.einsum("wj,wj->w", kk, p_tot) * a * np.exp(-jw * loop.delay)
    ours = loop.open_loop.response(omega)[:, 0, 0]
    np.testing.assert_allclose(ours, hand, rtol=1e-8, atol=1e-12 * np.abs(hand).max())
    assert actuator(v.actuator, channel="pitch").outputs[-1] != base + "_ddot"


def test_fold_derivative_inputs_is_exact_and_drops_feedthrough_outputs():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(4, 4)) - 3 * np.eye(4)
    b = rng.normal(size=(4, 3))
    c = rng.normal(size=(3, 4))
    d = np.zeros((3, 3))
    d[2, 2] = 0.7  # output y2 feeds through from the derivative input
    sys = LinearSystem(
        a,
        b,
        c,
        d,
        tuple(f"x{i}" for i in range(4)),
        ("u", "v", "vdot"),
        ("y0", "y1", "y2"),
        name="s",
    )
    folded, removed = fold_derivative_inputs(sys, [("vdot", "v")])
    assert removed == ("y2",) and folded.inputs == ("u", "v") and folded.outputs == ("y0", "y1")
    w = np.logspace(-2, 2, 50)
    g = sys.frequency_response(w)
    want = g[:, :2, 1] + 1j * w[:, None] * g[:, :2, 2]
    np.testing.assert_allclose(folded.frequency_response(w)[:, :, 1], want, rtol=1e-10)
    np.testing.assert_allclose(folded.frequency_response(w)[:, :, 0], g[:, :2, 0], rtol=1e-12)


def test_first_order_actuator_with_accelerometer_feedback_on_heavy_engines_is_a_load_error():
    doc = _doc("quickstart", "first_order")
    doc["sensors"].append({"name": "acc", "kind": "accelerometer", "station": "imu"})
    doc["controller"]["accelerometer"] = "acc"
    doc["controller"]["pitch"]["ka"] = 1e-3
    with pytest.raises(VehicleDataError, match=r"actuator\.model.*first-order.*δ̈.*second"):
        _load(doc, "quickstart")
    doc["controller"]["pitch"]["ka"] = 0.0
    _load(doc, "quickstart")  # an unread accelerometer is no conflict
