"""The channel split and the candidate-law evaluation against the assembled TVC loop."""

import dataclasses

import numpy as np
import pytest

from rocketlin.analysis import prepare_loop
from rocketlin.analysis.vehicle import slice_margins
from rocketlin.blocks import filter_from_spec
from rocketlin.design import (
    DesignLaw,
    filter_response,
    grid_margins,
    loop_channels,
    loop_response,
    loop_state_space,
    place_pd,
)
from rocketlin.errors import ModelError
from rocketlin.loops import LoopOptions, tvc_loop
from rocketlin.vehicle import AxisGains, FilterSpec, load_vehicle

FILTERS = (
    FilterSpec("lowpass2", {"omega": 20.0, "zeta": 0.6}, path="command"),
    FilterSpec("leadlag", {"omega_zero": 2.0, "omega_pole": 6.0}, path="rate"),
    FilterSpec("notch", {"omega": 30.0, "zeta_num": 0.05, "zeta_den": 0.5}, path="attitude"),
    FilterSpec("butterworth", {"omega": 40.0, "order": 3}, path="accel"),
)


@pytest.fixture(scope="module")
def heavy():
    return load_vehicle("vehicles/heavy_launcher.toml")


def test_filter_responses_match_the_state_space_filters():
    w = np.geomspace(0.1, 300.0, 57)
    for f in FILTERS:
        sys = filter_from_spec(f)
        ref = np.array([(sys.C @ np.linalg.solve(1j * x * np.eye(sys.nstates) - sys.A, sys.B)
                         + sys.D)[0, 0] for x in w])  # fmt: skip
        assert filter_response(f, w) == pytest.approx(ref, rel=1e-10, abs=1e-14)


def test_loop_response_and_state_space_equal_the_assembled_loop(heavy):
    s = heavy.slices[2]
    ch = loop_channels(heavy, s, axis="pitch", accelerometer=True)
    gains = AxisGains(kp=3.0, kd=2.0, ki=0.3, ka=0.001)
    law = DesignLaw(gains, FILTERS)
    vf = dataclasses.replace(
        heavy, controller=dataclasses.replace(heavy.controller, filters=FILTERS)
    )
    ref = tvc_loop(vf, s, axis="pitch", options=LoopOptions(gains=gains))
    w = np.asarray(ch.omega)
    expected = prepare_loop(ref.system, delay=ref.delay).response(w)
    assert loop_response(ch, law) == pytest.approx(expected, rel=1e-6)
    A, b, c, d = loop_state_space(ch, law)
    assert A.shape[0] == ref.system.nstates
    mine = prepare_loop((A, b[:, None], c[None, :], [[d]]), delay=ch.delay).response(w)
    assert mine == pytest.approx(expected, rel=1e-6)
    assert ch.n_unstable == prepare_loop(ref.system, delay=ref.delay).n_unstable_poles


def test_accelerometer_gain_needs_the_channel(heavy):
    ch = loop_channels(heavy, heavy.slices[0], axis="yaw")
    with pytest.raises(ModelError, match="accelerometer"):
        loop_response(ch, DesignLaw(AxisGains(kp=1.0, kd=1.0, ka=0.1)))


def test_surrogate_agrees_with_the_margins_engine():
    v = load_vehicle("vehicles/quickstart.toml")
    filters = (FilterSpec("lowpass2", {"omega": 12.0, "zeta": 0.7}, path="command"),)
    vf = dataclasses.replace(v, controller=dataclasses.replace(v.controller, filters=filters))
    compared = 0
    for s in v.slices:
        ch = loop_channels(v, s, axis="pitch", drift_frequency=0.05)
        for wc, zeta in [(1.5, 0.9), (2.5, 0.7), (4.0, 0.5)]:
            g = place_pd(ch.rigid, omega_c=wc, zeta=zeta)
            gm = grid_margins(ch, DesignLaw(g, filters), v.criteria)
            em = slice_margins(
                vf, s, axis="pitch", options=LoopOptions(gains=g), drift_frequency=0.05
            )
            assert gm.stable == em.report.stable
            if not gm.stable:
                continue
            engine = {x.name: x for x in em.report.verdicts}
            for x in gm.verdicts:
                if x.name == "rigid_crossover":  # the design's own floor: no engine verdict
                    continue
                e = engine[x.name]
                if np.isfinite(e.value) and np.isfinite(x.value):
                    tol = 0.3 if x.unit == "dB" else 1.5
                    assert x.value == pytest.approx(e.value, abs=tol), x.name
                    compared += 1
    assert compared > 20
