"""Rigid-body placement and closed-form margins (docs/theory/design.md), checked against the closed
loop's roots, the margins engine and python-control."""

import numpy as np
import pytest

from rocketlin.analysis import stability_margins
from rocketlin.design import (
    place_pd,
    place_pid,
    placement_of,
    rigid_loop,
    rigid_margins,
    rigid_plant,
)
from rocketlin.design.rigid import RigidPlant
from rocketlin.errors import ModelError
from rocketlin.vehicle import AxisGains, load_vehicle, slice_summary

PLANTS = [RigidPlant(mu_alpha=1.2, mu_c=0.75), RigidPlant(mu_alpha=-0.4, mu_c=3.0),
          RigidPlant(mu_alpha=0.0, mu_c=8.4)]  # fmt: skip


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize(("wc", "zeta"), [(1.5, 0.7), (0.8, 0.3), (3.0, 1.2)])
def test_pd_placement_puts_the_rigid_poles_at_the_target(plant, wc, zeta):
    g = place_pd(plant, omega_c=wc, zeta=zeta)
    # closed loop s² + μ_c K_D s + μ_c K_P − μ_α
    roots = np.roots([1.0, plant.mu_c * g.kd, plant.mu_c * g.kp - plant.mu_alpha])
    wn = np.sqrt(np.prod(roots).real)
    assert wn == pytest.approx(wc, rel=1e-12)
    assert -np.sum(roots).real / (2 * wn) == pytest.approx(zeta, rel=1e-12)
    assert placement_of(plant, g) == pytest.approx((wc, zeta), rel=1e-12)


@pytest.mark.parametrize("plant", PLANTS)
def test_pid_placement_roots(plant):
    g = place_pid(plant, omega_c=1.3, zeta=0.6, omega_i=0.2)
    roots = np.roots(
        [1.0, plant.mu_c * g.kd, plant.mu_c * g.kp - plant.mu_alpha, plant.mu_c * g.ki]
    )
    expected = np.roots(np.polymul([1.0, 2 * 0.6 * 1.3, 1.3**2], [1.0, 0.2]))
    assert np.sort_complex(roots) == pytest.approx(np.sort_complex(expected), rel=1e-9)


def test_closed_form_example_of_the_domain_notes():
    # K_P = 2μ_α/μ_c, K_D = √μ_α/μ_c: 6.02 dB gain reduction, PM 29.71° at 1.1414·√μ_α
    mu_a, mu_c = 1.7, 0.9
    plant = RigidPlant(mu_alpha=mu_a, mu_c=mu_c)
    m = rigid_margins(plant, AxisGains(kp=2 * mu_a / mu_c, kd=np.sqrt(mu_a) / mu_c))
    assert m.stable
    assert m.aero_gain_margin_db == pytest.approx(20 * np.log10(2.0), abs=1e-12)  # 6.0206 dB
    x = (np.sqrt(13.0) - 1.0) / 2.0  # x² + x − 3 = 0
    assert m.crossover == pytest.approx(np.sqrt(x * mu_a), rel=1e-12)
    assert m.crossover / np.sqrt(mu_a) == pytest.approx(1.1414, abs=5e-5)
    assert m.phase_margin_deg == pytest.approx(np.degrees(np.arctan(np.sqrt(x) / 2)), abs=1e-10)
    assert m.phase_margin_deg == pytest.approx(29.71, abs=5e-3)


def test_engine_reproduces_the_closed_form_margins_on_the_rigid_loop():
    mu_a, mu_c = 1.7, 0.9
    plant = RigidPlant(mu_alpha=mu_a, mu_c=mu_c)
    g = AxisGains(kp=2 * mu_a / mu_c, kd=np.sqrt(mu_a) / mu_c)
    closed = rigid_margins(plant, g)
    report = stability_margins(rigid_loop(plant, g))
    assert report.stable
    (gc,) = report.crossings.gain
    assert gc.frequency == pytest.approx(closed.crossover, rel=1e-9)
    assert gc.margin == pytest.approx(closed.phase_margin_deg, abs=1e-8)
    dc = [c for c in report.crossings.phase if c.frequency == 0.0]
    assert dc and dc[0].magnitude_db == pytest.approx(closed.aero_gain_margin_db, abs=1e-9)


def test_python_control_agrees_on_a_designed_rigid_loop():
    import control

    plant = RigidPlant(mu_alpha=0.9, mu_c=1.4)
    g = place_pd(plant, omega_c=1.6, zeta=0.7)
    sys = rigid_loop(plant, g)
    gm, pm, wcg, wcp = control.margin(control.ss(sys.A, sys.B, sys.C, sys.D))
    closed = rigid_margins(plant, g)
    assert pm == pytest.approx(closed.phase_margin_deg, abs=1e-6)
    assert wcp == pytest.approx(closed.crossover, rel=1e-6)
    assert 20 * np.log10(1 / gm) == pytest.approx(closed.aero_gain_margin_db, abs=1e-6)


def test_rigid_plant_matches_the_slice_summary_and_is_axisymmetric():
    v = load_vehicle("vehicles/heavy_launcher.toml")
    for s in v.slices:
        sm = slice_summary(v, s)
        p = rigid_plant(v, s, axis="pitch")
        y = rigid_plant(v, s, axis="yaw")
        assert p.mu_alpha == pytest.approx(sm.mu_alpha, rel=1e-12, abs=1e-15)
        assert p.mu_c == pytest.approx(sm.mu_c, rel=1e-12)
        assert y.mu_alpha == pytest.approx(p.mu_alpha, rel=1e-9, abs=1e-15)
        assert y.mu_c == pytest.approx(p.mu_c, rel=1e-9)


def test_bad_targets_are_rejected():
    plant = PLANTS[0]
    with pytest.raises(ModelError, match="omega_c"):
        place_pd(plant, omega_c=-1.0, zeta=0.7)
    with pytest.raises(ModelError, match="do not stabilise"):
        placement_of(plant, AxisGains(kp=0.1, kd=1.0))
    with pytest.raises(ModelError, match="μ_c"):
        RigidPlant(mu_alpha=1.0, mu_c=0.0)
