"""Filter design helpers evaluated over all slices: what they promise is checked on the loops."""

import numpy as np
import pytest

from rocketlin.design import (
    DesignLaw,
    design_lead_lag,
    design_lowpass,
    design_notch,
    filter_response,
    grid_margins,
    loop_channels,
    place_pd,
)
from rocketlin.vehicle import load_vehicle


@pytest.fixture(scope="module")
def loops():
    v = load_vehicle("vehicles/quickstart.toml")
    chs = [loop_channels(v, s, axis="pitch", drift_frequency=0.05) for s in v.slices]
    laws = [DesignLaw(place_pd(ch.rigid, omega_c=1.8, zeta=0.8)) for ch in chs]
    return v, chs, laws


def test_lowpass_gain_stabilises_every_mode_above_its_frequency(loops):
    v, chs, laws = loops
    above = 60.0
    d = design_lowpass(chs, laws, v.criteria, above=above, reserve_db=1.0)
    assert d.spec.kind == "lowpass2" and d.spec.path == "command"
    for ch, law, e in zip(chs, laws, d.effects, strict=True):
        gm = grid_margins(ch, DesignLaw(law.gains, (d.spec,)), v.criteria, refine=False)
        for name, stab, margin, _ in gm.modes:
            mode = next(m for m in ch.modes.modes if m.name == name)
            if mode.frequency >= above:
                assert stab == "gain" and margin >= v.criteria.flex_gain_margin_db + 1.0 - 1e-6
        # the PM loss reported is the filter's phase lag at the loop's crossover
        lag = -np.degrees(np.angle(filter_response(d.spec, np.array([e.crossover]))[0]))
        assert e.phase_loss_deg == pytest.approx(lag)
    assert d.max_phase_loss_deg == pytest.approx(max(e.phase_loss_deg for e in d.effects))


def test_a_tighter_phase_loss_bound_makes_the_design_infeasible(loops):
    v, chs, laws = loops
    d = design_lowpass(chs, laws, v.criteria, above=25.0, max_phase_loss_deg=1.0)
    assert not d.feasible and d.max_phase_loss_deg > 1.0


def test_notch_depth_covers_the_worst_slice(loops):
    v, chs, laws = loops
    d = design_notch(chs, laws, v.criteria, mode="slosh.prop", zeta_den=0.3, reserve_db=0.5)
    p = d.spec.params
    depth = 20 * np.log10(p["zeta_num"] / p["zeta_den"])
    assert depth <= 0.0
    assert filter_response(d.spec, np.array([p["omega"]]))[0] == pytest.approx(10 ** (depth / 20))


def test_lead_lag_has_its_maximum_phase_at_the_mode(loops):
    v, chs, laws = loops
    d = design_lead_lag(chs, laws, v.criteria, mode="bend1.pitch", max_shift_deg=40.0)
    wz, wp = d.spec.params["omega_zero"], d.spec.params["omega_pole"]
    wm = np.sqrt(wz * wp)
    r = max(wz, wp) / min(wz, wp)
    phase = np.degrees(np.angle(filter_response(d.spec, np.array([wm]))[0]))
    assert abs(phase) == pytest.approx(np.degrees(np.arcsin((r - 1) / (r + 1))), rel=1e-9)
    assert abs(phase) <= 40.0 + 1e-9
    w = np.geomspace(wm / 10, wm * 10, 2001)
    ph = np.degrees(np.angle(filter_response(d.spec, w)))
    assert w[np.argmax(np.abs(ph))] == pytest.approx(wm, rel=0.01)


def test_coupled_slosh_frequency_is_the_loop_pole():
    from rocketlin.design import coupled_frequency

    v = load_vehicle("vehicles/heavy_launcher.toml")
    ch = loop_channels(v, v.slices[2], axis="pitch")
    w = coupled_frequency(ch, "slosh.lox2")
    poles = np.linalg.eigvals(np.asarray(ch.A))
    assert np.min(np.abs(np.abs(poles) - w)) < 1e-12
    lox2 = next(m for m in ch.modes.modes if m.name == "slosh.lox2")
    assert abs(w / lox2.frequency - 1) < 0.3
