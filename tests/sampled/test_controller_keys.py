"""The vehicle file's flight computer keys, anti-aliasing filters and coefficient-given filters."""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from rocketlin.analysis import prepare_loop
from rocketlin.blocks import butterworth, control_law, discretize
from rocketlin.errors import VehicleDataError
from rocketlin.loops import tvc_loop
from rocketlin.vehicle import AxisGains, load_vehicle, vehicle_from_dict, write_vehicle

ROOT = Path(__file__).resolve().parents[2]
# the heavy launcher with its preliminary law: the tests below start from its one command filter
# (a 25 rad/s, ζ = 0.7 low-pass), fixed whatever the example's current design
HEAVY = ROOT / "vehicles" / "heavy_launcher_preliminary.toml"
DOC = tomllib.loads(HEAVY.read_text())


def _load(**controller):
    doc = copy.deepcopy(DOC)
    for k, v in controller.items():
        if v is None:
            doc["controller"].pop(k, None)
        else:
            doc["controller"][k] = v
    return vehicle_from_dict(doc, source="heavy.toml", base_dir=HEAVY.parent)


AA = [{"kind": "butterworth", "omega": 300.0, "order": 2, "name": "aa"}]


def test_keys_load_and_round_trip(tmp_path):
    v = _load(sampling="exact", computation_delay_frames=0.25, discretisation="tustin",
              anti_aliasing=[dict(AA[0], sensors=["gyro_fwd", "gyro_aft"])])  # fmt: skip
    ctl = v.controller
    assert ctl.sampling == "exact" and ctl.discretisation == "tustin"
    assert ctl.computation_delay == pytest.approx(0.25 / 50.0)
    assert ctl.anti_aliasing[0].sensors == ("gyro_fwd", "gyro_aft")
    assert ctl.anti_aliasing[0].filter.params["omega"] == 300.0
    back = load_vehicle(write_vehicle(v, tmp_path / "v.toml"))
    assert back.controller.sampling == "exact"
    assert back.controller.computation_delay == pytest.approx(ctl.computation_delay)
    assert back.controller.anti_aliasing == ctl.anti_aliasing
    # the file's choice is the loop's default; the 20 + 5 ms delay is 1 frame + 0.25 T
    loop = tvc_loop(v, v.slices[1])
    assert loop.sampling == "exact" and loop.delay == pytest.approx(0.02)
    assert "1 frame(s) + 0.250 T" in loop.delay_model


@pytest.mark.parametrize(
    ("keys", "match"),
    [
        ({"computation_delay": 0.001, "computation_delay_frames": 0.1}, "not both"),
        ({"sampling": "exact", "sample_rate": None}, "needs sample_rate"),
        ({"sampling": "fast"}, "sampling"),
        ({"anti_aliasing": [dict(AA[0], sensors=["nope"])]}, "no sensor called 'nope'"),
        ({"anti_aliasing": [{"kind": "discrete", "num": [1.0], "den": [1.0, 0.0]}]}, "analog"),
        (
            {"sample_rate": None, "filters": [{"kind": "discrete", "num": [1.0], "den": [1.0]}]},
            "needs \\[controller\\] sample_rate",
        ),
    ],
)
def test_bad_keys_name_the_key(keys, match):
    with pytest.raises(VehicleDataError, match=match) as info:
        _load(**keys)
    assert "heavy.toml: controller" in str(info.value)


def test_anti_aliasing_filter_on_every_sensor_multiplies_the_loop():
    """The same analog filter on every sensor path the law reads is a common factor of L."""
    plain = _load()
    aa = _load(anti_aliasing=AA)
    s = plain.slices[2]
    w = np.logspace(-1, 2.3, 200)
    l0 = prepare_loop(tvc_loop(plain, s).system, delay=tvc_loop(plain, s).delay).response(w)
    la = tvc_loop(aa, s)
    l1 = prepare_loop(la.system, delay=la.delay).response(w)
    h = butterworth(300.0, 2).frequency_response(w)[:, 0, 0]
    np.testing.assert_allclose(l1, l0 * h, rtol=1e-7, atol=1e-9 * np.abs(l0).max())
    assert la.system.nstates == tvc_loop(plain, s).system.nstates + 2 * 3  # 3 sensors read


def test_discrete_filter_from_coefficients_equals_the_tustin_of_its_prototype():
    """A command filter given in z (the Tustin map of the file's 25 rad/s low-pass, computed
    here by scipy) flies as the continuous filter realised with discretisation = 'tustin'."""
    t = 1 / 50.0
    num, den, _ = scipy.signal.cont2discrete(([625.0], [1.0, 35.0, 625.0]), t, method="bilinear")
    coeff = _load(
        sampling="exact",
        filters=[{"kind": "discrete", "path": "command", "name": "bending",
                  "num": list(np.ravel(num)), "den": list(den)}],
    )  # fmt: skip
    tustin = _load(sampling="exact", discretisation="tustin")
    s = coeff.slices[2]
    w = np.linspace(0.1, 0.99 * np.pi / t, 300)
    la, lb = tvc_loop(coeff, s), tvc_loop(tustin, s)
    ra = prepare_loop(la.system, delay=la.delay).response(w)
    rb = prepare_loop(lb.system, delay=lb.delay).response(w)
    np.testing.assert_allclose(ra, rb, rtol=1e-6, atol=1e-9 * np.abs(rb).max())


def test_prewarped_law_filter_keeps_its_corner_response():
    """With prewarping the discrete law's low-pass has |F| = 1/(2ζ) at e^{jω₀T} exactly."""
    v = _load()
    t = 1 / 50.0
    gains = AxisGains(kp=1.0)
    for prewarp, expect_exact in ((True, True), (False, False)):
        law = control_law(v.controller, "pitch", gains=gains, sample_period=t, prewarp=prewarp)
        law_d = discretize(law, t, method="tustin")
        att = law_d.input_index("imu.pitch.attitude")
        g = abs(law_d.frequency_response(np.array([25.0]))[0, 0, att])
        assert bool(g == pytest.approx(1 / (2 * 0.7), rel=1e-9)) is expect_exact
