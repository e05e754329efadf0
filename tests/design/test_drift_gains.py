"""Drift feedback (kv, kpos, kvel) through the design layer: the channels hold the vehicle's drift
gains, the candidate-law evaluation equals the assembled loop with them, and a design carries
them into its schedule and its written file as the vehicle flies them."""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest

from rocketlin.analysis import prepare_loop
from rocketlin.blocks import gains_at
from rocketlin.design import (
    DesignLaw,
    build_schedule,
    controller_table,
    grid_margins,
    loop_channels,
    loop_response,
    loop_state_space,
    with_drift,
    with_schedule,
)
from rocketlin.errors import ModelError
from rocketlin.loops import LoopOptions, tvc_loop
from rocketlin.vehicle import AxisGains, FilterSpec, load_vehicle, vehicle_from_dict

ROOT = Path(__file__).resolve().parents[2]
KVEL = [1.0e-3, 1.5e-3, 1.0e-3]  # rad/(m/s), scheduled at the quickstart's slice times
KPOS = 2.0e-5  # rad/m, fixed
KV = -4.0e-4  # rad/(m/s) on the integrated accelerometer, fixed (a separate vehicle)
FILTERS = (
    FilterSpec("lowpass2", {"omega": 12.0, "zeta": 0.7}, path="command"),
    FilterSpec("leadlag", {"omega_zero": 2.0, "omega_pole": 6.0}, path="accel"),
)


def _doc() -> dict:
    return tomllib.loads((ROOT / "vehicles" / "quickstart.toml").read_text(encoding="utf-8"))


def _drifting(*, nav: bool = True, kv: float = 0.0):
    """The quickstart with an INS and an accelerometer at the IMU, flying kpos (fixed) and kvel
    (scheduled) in pitch when ``nav``, and ``kv``; each closed loop stays stable."""
    doc = _doc()
    doc["sensors"] += [
        {"name": "ins", "kind": "navigation", "station": "imu"},
        {"name": "acc", "kind": "accelerometer", "station": "imu"},
    ]
    ctl = doc["controller"]
    ctl.update(navigation="ins", accelerometer="acc")
    if kv:
        ctl["pitch"]["kv"] = kv
    if nav:
        ctl["pitch"]["kpos"] = KPOS
        ctl["schedule"]["pitch"]["kvel"] = KVEL
    return vehicle_from_dict(doc, source="drifting.toml", base_dir=ROOT / "vehicles")


@pytest.fixture(scope="module")
def drifting():
    return _drifting()


def _assembled(vehicle, s, gains, filters=FILTERS):
    vf = dataclasses.replace(
        vehicle, controller=dataclasses.replace(vehicle.controller, filters=filters)
    )
    ref = tvc_loop(vf, s, axis="pitch", options=LoopOptions(gains=gains))
    return ref, prepare_loop(ref.system, delay=ref.delay)


@pytest.mark.parametrize(
    ("k", "nav", "kv"), [(0, True, 0.0), (2, True, 0.0), (1, False, KV), (2, True, KV)]
)
def test_channels_hold_the_drift_gains_and_equal_the_assembled_loop(k, nav, kv):
    """loop_response and loop_state_space of an attitude-only law on the channels equal the TVC
    loop assembled with the law plus the vehicle's drift gains at the slice (an independent
    assembly by the loops layer); without the drift gains the loop differs."""
    vehicle = _drifting(nav=nav, kv=kv)
    s = vehicle.slices[k]
    ch = loop_channels(vehicle, s, axis="pitch", accelerometer=False)
    held = AxisGains(kv=kv, kpos=KPOS if nav else 0.0, kvel=KVEL[k] if nav else 0.0)
    assert ch.drift == held
    assert ("accel" in ch.available) == bool(kv)  # kv ≠ 0 needs the accelerometer channel
    ka = 2e-3 if kv else 0.0
    filters = FILTERS if kv else FILTERS[:1]  # no accelerometer path without kv, ka
    law = DesignLaw(AxisGains(kp=0.3, kd=0.3, ki=0.05, ka=ka), filters)
    full = dataclasses.replace(law.gains, kv=held.kv, kpos=held.kpos, kvel=held.kvel)
    ref, prepared = _assembled(vehicle, s, full, filters)
    w = np.asarray(ch.omega)
    expected = prepared.response(w)
    assert loop_response(ch, law) == pytest.approx(expected, rel=1e-6)
    assert loop_response(ch, DesignLaw(full, filters)) == pytest.approx(expected, rel=1e-6)
    A, b, c, d = loop_state_space(ch, law)
    assert A.shape[0] == ref.system.nstates  # both integrators (ki, kv), no spurious state
    mine = prepare_loop((A, b[:, None], c[None, :], [[d]]), delay=ch.delay).response(w)
    assert mine == pytest.approx(expected, rel=1e-6)
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(A)),
        np.sort_complex(np.linalg.eigvals(ref.system.A)),
        rtol=1e-7,
        atol=1e-9,
    )
    _, bare = _assembled(vehicle, s, law.gains, filters)
    low = w < 1.0
    assert np.max(np.abs(bare.response(w[low]) / expected[low] - 1.0)) > 0.05


def test_a_law_stating_other_drift_gains_is_refused(drifting):
    ch = loop_channels(drifting, drifting.slices[0], axis="pitch")
    g = AxisGains(kp=0.3, kd=0.3)
    assert with_drift(ch, g) == AxisGains(kp=0.3, kd=0.3, kpos=KPOS, kvel=KVEL[0])
    with pytest.raises(ModelError, match=r"kvel=0\.01 \(the channels hold 0\.001\)"):
        loop_response(ch, DesignLaw(dataclasses.replace(g, kvel=0.01)))
    with pytest.raises(ModelError, match="kpos"):
        loop_state_space(ch, DesignLaw(dataclasses.replace(g, kpos=1.0)))


def test_channels_without_drift_gains_are_unchanged():
    v = load_vehicle("vehicles/quickstart.toml")
    ch = loop_channels(v, v.slices[1], axis="pitch")
    assert ch.drift == AxisGains() and not ch.has_nav
    assert not np.any(ch.C_nav) and not np.any(ch.H_nav)
    assert ch.available == ("attitude", "rate")


def test_surrogate_margins_see_the_drift_feedback(drifting):
    """The aero gain margin of the surrogate with held kvel, kpos equals the engine's on the
    assembled loop, and differs from the margin without them (the held feedback is used)."""
    from rocketlin.analysis.vehicle import slice_margins

    s = drifting.slices[1]
    ch = loop_channels(drifting, s, axis="pitch", drift_frequency=0.05)
    g = gains_at(drifting.controller, "pitch", t=s.t)
    attitude = AxisGains(kp=g.kp, kd=g.kd)
    filters = drifting.controller.filters
    gm = grid_margins(ch, DesignLaw(attitude, filters), drifting.criteria)
    em = slice_margins(drifting, s, axis="pitch", drift_frequency=0.05)
    engine = {x.name: x.value for x in em.report.verdicts}
    mine = {x.name: x.value for x in gm.verdicts}
    assert mine["aero_gain_margin"] == pytest.approx(engine["aero_gain_margin"], abs=0.3)
    plain = dataclasses.replace(
        drifting, controller=dataclasses.replace(drifting.controller, navigation=None)
    )
    plain = dataclasses.replace(
        plain,
        controller=dataclasses.replace(
            plain.controller,
            axes={"pitch": attitude, "yaw": plain.controller.axes["yaw"]},
            schedule=None,
        ),
    )
    no_drift = grid_margins(loop_channels(plain, s, axis="pitch", drift_frequency=0.05),
                            DesignLaw(attitude, filters), drifting.criteria)  # fmt: skip
    other = {x.name: x.value for x in no_drift.verdicts}
    assert abs(other["aero_gain_margin"] - mine["aero_gain_margin"]) > 0.1


def test_schedule_and_written_file_carry_the_drift_gains_as_flown():
    """Per-slice designed gains with the held drift gains become a schedule whose values at the
    slice times are the vehicle's; the written [controller] reloads to the same gains in SI
    (kpos per L, kv and kvel per L/s in a file of length unit L)."""
    drifting = _drifting(kv=KV)
    times = [s.t for s in drifting.slices]
    chans = [loop_channels(drifting, s, axis="pitch") for s in drifting.slices]
    designed = [with_drift(ch, AxisGains(kp=0.2 + 0.1 * i, kd=0.3)) for i, ch in enumerate(chans)]
    sched = build_schedule(times, {"pitch": designed})
    np.testing.assert_allclose(sched.gains["pitch"]["kvel"], KVEL)
    np.testing.assert_allclose(sched.gains["pitch"]["kpos"], KPOS)
    np.testing.assert_allclose(sched.gains["pitch"]["kv"], KV)
    v2 = with_schedule(drifting, sched, drifting.controller.filters)
    for s, kvel in zip(drifting.slices, KVEL, strict=True):
        g = gains_at(v2.controller, "pitch", t=s.t)
        assert (g.kv, g.kpos, g.kvel) == pytest.approx((KV, KPOS, kvel), rel=1e-12)
    doc = _doc()
    doc["controller"] = controller_table(v2)
    assert doc["controller"]["navigation"] == "ins"
    doc["sensors"] += [
        {"name": "ins", "kind": "navigation", "station": "imu"},
        {"name": "acc", "kind": "accelerometer", "station": "imu"},
    ]
    back = vehicle_from_dict(doc, source="w.toml", base_dir=ROOT / "vehicles")
    for s in drifting.slices:
        assert gains_at(back.controller, "pitch", t=s.t) == gains_at(v2.controller, "pitch", t=s.t)
    # in inches: 1 rad/(m/s) = 0.0254 rad/(in/s), 1 rad/m = 0.0254 rad/in
    inch = controller_table(v2, length_m=0.0254)
    assert inch["schedule"]["pitch"]["kvel"] == pytest.approx([x * 0.0254 for x in KVEL])
    assert inch["schedule"]["pitch"]["kpos"] == pytest.approx([KPOS * 0.0254] * 3)
    assert inch["pitch"]["kv"] == pytest.approx(KV * 0.0254)
    assert inch["pitch"]["kp"] == pytest.approx(v2.controller.axes["pitch"].kp)


@pytest.mark.slow
def test_a_design_keeps_the_drift_gains_the_vehicle_flies():
    """design_vehicle tunes the attitude gains around the held drift feedback: the designed
    vehicle flies the file's kpos, kvel at every slice, its verification ran with them in the
    loop, and the attitude gains changed."""
    from rocketlin.design import DesignOptions, design_vehicle

    v = _drifting()
    d = design_vehicle(v, options=DesignOptions(axes=("pitch",), per_interval=0, rounds=1))
    for s, kvel in zip(v.slices, KVEL, strict=True):
        g = gains_at(d.vehicle.controller, "pitch", t=s.t)
        assert (g.kpos, g.kvel) == pytest.approx((KPOS, kvel), rel=1e-12)
        assert g.kp != pytest.approx(gains_at(v.controller, "pitch", t=s.t).kp, rel=1e-3)
    for sd in d.slices:
        assert (sd.gains.kpos, sd.gains.kvel) == pytest.approx(
            (KPOS, KVEL[[x.name for x in v.slices].index(sd.slice_name)])
        )
    assert d.checks and all(c.skipped is None for c in d.checks)


@pytest.mark.parametrize("kv", [0.0, KV])
def test_convex_step_model_of_the_loop_includes_the_held_drift_feedback(kv):
    """The convex gain step's affine loop model (gains × unit responses + the held row) equals
    loop_response of the same law on the same grid."""
    from rocketlin.design import ConvexOptions, DesignPoint, GainStructure
    from rocketlin.design.convex import _Setup

    vehicle = _drifting(kv=kv)
    ch = loop_channels(vehicle, vehicle.slices[1], axis="pitch")
    point = DesignPoint.at_row(ch, 0)
    table = np.array([[0.35, 0.3]])
    setup = _Setup([point], FILTERS[:1], GainStructure(), table, vehicle.criteria,
                   ConvexOptions(), [{}], 20.0)  # fmt: skip
    w = setup.grids[0]
    mine = setup.loop(0, table.ravel())
    expected = loop_response(ch, DesignLaw(AxisGains(kp=0.35, kd=0.3), FILTERS[:1]), w)
    assert mine == pytest.approx(expected, rel=1e-9)
    assert ch.has_nav


def test_channels_of_an_axis_without_gains_yet_hold_no_drift():
    """A vehicle file not designed yet (no [controller.pitch], no schedule) still splits."""
    v = load_vehicle("vehicles/quickstart.toml")
    ctl = v.controller
    bare = dataclasses.replace(
        v, controller=dataclasses.replace(ctl, axes={"yaw": ctl.axes["yaw"]}, schedule=None)
    )
    ch = loop_channels(bare, v.slices[0], axis="pitch")
    assert ch.drift == AxisGains() and ch.available == ("attitude", "rate")
