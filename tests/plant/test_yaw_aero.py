"""Yaw aerodynamics use the side-force slope N_β, pitch the normal-force slope N_α.

Every example vehicle is axisymmetric (N_β = N_α), where a swapped coefficient is invisible. Here
the quick-start vehicle gets N_β = 1.7·N_α at max q̄. Invariant: for a vehicle symmetric in its
mass properties, modes and sensors, the yaw plant with side-force slope X has the poles of the
pitch plant with normal-force slope X (yaw mirrors pitch, docs/theory/conventions.md).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from rocketlin.plant import build_plant
from rocketlin.vehicle import load_vehicle, write_vehicle

REPO = Path(__file__).resolve().parents[2]


def _with_aero(vehicle, index, *, n_alpha, n_beta):
    s = vehicle.slices[index]
    aero = dataclasses.replace(s.aero, n_alpha=n_alpha, n_beta=n_beta, cn_alpha=None, ref_area=None)
    slices = list(vehicle.slices)
    slices[index] = dataclasses.replace(s, aero=aero)
    return dataclasses.replace(vehicle, slices=tuple(slices))


def _axis_plant(vehicle, index, axis):
    from rocketlin.plant import PlantOptions

    return build_plant(vehicle, vehicle.slices[index], options=PlantOptions(plane=axis))


def test_yaw_plant_uses_n_beta_and_pitch_uses_n_alpha():
    v = load_vehicle(REPO / "vehicles" / "quickstart.toml")
    k = 1  # max q̄
    na = v.slices[k].aero.n_alpha
    assert na > 0
    asym = _with_aero(v, k, n_alpha=na, n_beta=1.7 * na)
    yaw = np.sort_complex(_axis_plant(asym, k, "yaw").poles())
    pitch = np.sort_complex(_axis_plant(asym, k, "pitch").poles())
    # yaw with N_β = 1.7 N_α is pitch with N_α := 1.7 N_α ...
    swapped = _with_aero(v, k, n_alpha=1.7 * na, n_beta=na)
    np.testing.assert_allclose(
        yaw, np.sort_complex(_axis_plant(swapped, k, "pitch").poles()), rtol=1e-9, atol=1e-9
    )
    # ... and pitch keeps N_α: equal to the symmetric vehicle's pitch plant
    np.testing.assert_allclose(
        pitch, np.sort_complex(_axis_plant(v, k, "pitch").poles()), rtol=1e-9, atol=1e-9
    )
    # the aerodynamic divergence pole moves with the side-force slope (the change is visible)
    assert np.max(yaw.real) > np.max(pitch.real) * 1.1


def test_writer_keeps_n_beta_distinct_from_n_alpha(tmp_path):
    v = load_vehicle(REPO / "vehicles" / "quickstart.toml")
    k = 1
    s = v.slices[k]
    # the file's coefficient form: C_Nα and C_Nβ on the same reference area
    cn_a = s.aero.n_alpha / (s.qbar * s.aero.ref_area)
    aero = dataclasses.replace(s.aero, n_beta=0.6 * s.aero.n_alpha)
    slices = list(v.slices)
    slices[k] = dataclasses.replace(s, aero=aero)
    v2 = dataclasses.replace(v, slices=tuple(slices))
    for units in ("SI", "in-slinch-s"):
        back = load_vehicle(write_vehicle(v2, tmp_path / units / "v.toml", units=units))
        got = back.slices[k].aero
        np.testing.assert_allclose(got.n_alpha, s.aero.n_alpha, rtol=1e-12)
        np.testing.assert_allclose(got.n_beta, 0.6 * s.aero.n_alpha, rtol=1e-12)
        if got.cn_alpha is not None:
            np.testing.assert_allclose(got.cn_alpha, cn_a, rtol=1e-12)


def _at_speed(vehicle, index, velocity, **aero):
    s = vehicle.slices[index]
    slices = list(vehicle.slices)
    slices[index] = dataclasses.replace(
        s, velocity=velocity, aero=dataclasses.replace(s.aero, cn_alpha=None, ref_area=None, **aero)
    )
    return dataclasses.replace(vehicle, slices=tuple(slices))


def _three_axis_poles(vehicle, index):
    from rocketlin.plant import PlantOptions

    plant = build_plant(vehicle, vehicle.slices[index], options=PlantOptions(plane="three_axis"))
    return np.sort_complex(plant.poles())


def test_three_axis_plant_with_only_a_side_force_mirrors_only_a_normal_force():
    """N_α = 0, N_β = X has the poles of N_α = X, N_β = 0 (yaw mirrors pitch on a symmetric
    vehicle): a zero pitch slope must not drop the yaw term that follows it."""
    v = load_vehicle(REPO / "vehicles" / "quickstart.toml")
    x = v.slices[1].aero.n_alpha
    side = _three_axis_poles(_with_aero(v, 1, n_alpha=0.0, n_beta=x), 1)
    normal = _three_axis_poles(_with_aero(v, 1, n_alpha=x, n_beta=0.0), 1)
    none = _three_axis_poles(_with_aero(v, 1, n_alpha=0.0, n_beta=0.0), 1)
    np.testing.assert_allclose(side, normal, rtol=1e-9, atol=1e-9)
    assert np.max(side.real) > np.max(none.real) + 1e-3  # the side force is visible


def test_airspeed_is_needed_only_where_there_is_an_aerodynamic_slope():
    """Zero slopes at zero airspeed (a hold-down or vacuum slice) build, and equal the plant at
    any airspeed; a non-zero slope needs V > 0 (C = N·…/V) and any V > 0 will do."""
    import pytest

    from rocketlin.errors import ModelError

    v = load_vehicle(REPO / "vehicles" / "quickstart.toml")
    still = _axis_plant(_at_speed(v, 0, 0.0, n_alpha=0.0, n_beta=0.0), 0, "pitch")
    moving = _axis_plant(_at_speed(v, 0, 3.0, n_alpha=0.0, n_beta=0.0), 0, "pitch")
    np.testing.assert_array_equal(np.sort_complex(still.poles()), np.sort_complex(moving.poles()))
    with pytest.raises(ModelError, match="needs a positive airspeed"):
        _axis_plant(_at_speed(v, 0, 0.0), 0, "pitch")
    slow = _axis_plant(_at_speed(v, 0, 0.5), 0, "pitch")
    assert np.all(np.isfinite(slow.poles()))


def test_aerodynamic_terms_of_both_planes_superpose():
    """The aerodynamic damping and stiffness are linear in the slopes and each plane adds its
    own: C(X, Y) = C(X, 0) + C(0, Y) − C(0, 0), same for K, with distinct non-zero X = N_α and
    Y = N_β (a plane's terms must add to the other's, not replace them)."""
    from rocketlin.plant import PlantOptions

    v = load_vehicle(REPO / "vehicles" / "quickstart.toml")
    x = v.slices[1].aero.n_alpha
    opts = PlantOptions(plane="three_axis", aero_on_modes=True)

    def plant(na, nb):
        vv = _with_aero(v, 1, n_alpha=na, n_beta=nb)
        return build_plant(vv, vv.slices[1], options=opts)

    both, pitch, yaw, none = plant(x, 1.7 * x), plant(x, 0.0), plant(0.0, 1.7 * x), plant(0, 0)
    for m in ("C", "K"):
        want = getattr(pitch, m) + getattr(yaw, m) - getattr(none, m)
        scale = np.max(np.abs(getattr(both, m)))
        np.testing.assert_allclose(getattr(both, m), want, rtol=0, atol=1e-12 * scale)
        assert np.max(np.abs(getattr(pitch, m) - getattr(none, m))) > 1e-6 * scale
        assert np.max(np.abs(getattr(yaw, m) - getattr(none, m))) > 1e-6 * scale
