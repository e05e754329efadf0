"""Tests of the free-free Euler–Bernoulli beam FEM (rocketlin.structures).

Expected values come from closed-form beam theory (free-free frequency equation
cosh βL · cos βL = 1 and its tip-mass extension, derived below), invariants of the generalised
eigenproblem (ΦᵀMΦ = I, ΦᵀKΦ = diag ω², rigid-body generalised masses) and exact scaling laws
(ω ∝ √EI), never from numbers produced by the code under test.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import brentq

import rocketlin.structures.beam_modes as beam_modes
from rocketlin.errors import ModelError, RocketlinError
from rocketlin.structures import (
    BeamModel,
    BeamModes,
    PointMass,
    free_free_modes,
    mass_properties,
    plane_matrices,
    sample_modes,
)
from rocketlin.vehicle.model import FEMBody, ModeSet, Station

BODY = FEMBody(includes_slosh=False, includes_engines=True)
TZ, TY, RY, RZ = 2, 1, 4, 5  # indices in (tx, ty, tz, rx, ry, rz)


def _roots(f, lo, hi, n_grid=4000):
    """All sign changes of ``f`` on [lo, hi], refined with brentq."""
    grid = np.linspace(lo, hi, n_grid)
    vals = np.array([f(g) for g in grid])
    return [
        brentq(f, grid[i], grid[i + 1], xtol=1e-14)
        for i in range(n_grid - 1)
        if np.sign(vals[i]) != np.sign(vals[i + 1])
    ]


def _free_free_beta_l(n):
    """First ``n`` roots of cosh λ · cos λ = 1, λ > 0 (written e^-λ-scaled to stay finite)."""
    return _roots(lambda lam: np.cos(lam) * (1 + np.exp(-2 * lam)) / 2 - np.exp(-lam), 1.0, 18.0)[
        :n
    ]


def _plane_vectors(modes, plane):
    """Mode vectors of one plane in its own DOF order [w0, w0', w1, w1', ...], and ω."""
    idx = [i for i, p in enumerate(modes.planes) if p == plane]
    phi = np.zeros((2 * modes.x.size, len(idx)))
    if plane == "pitch":  # tz = w, ry = -w'
        phi[0::2] = modes.shapes[idx, :, TZ].T
        phi[1::2] = -modes.shapes[idx, :, RY].T
    else:  # ty = w, rz = +w'
        phi[0::2] = modes.shapes[idx, :, TY].T
        phi[1::2] = modes.shapes[idx, :, RZ].T
    return phi, modes.frequencies[idx]


def _nonuniform_beam(**kw):
    """A tapered beam with uneven nodes and lumped masses (SI, launch-vehicle-like sizes)."""
    rng = np.random.default_rng(7)
    x = np.sort(np.concatenate(([0.0, 30.0], rng.uniform(0.5, 29.5, 24))))
    xm = 0.5 * (x[:-1] + x[1:])
    mass = 400.0 + 600.0 * xm / 30.0
    ei = 5e9 * (1.0 + 0.5 * np.cos(xm / 5.0))
    pts = (
        PointMass(x[0], 3000.0, inertia=[200.0, 900.0, 900.0], name="engine"),
        PointMass(x[-1], 1500.0, inertia=[100.0, 400.0, 400.0], name="payload"),
        PointMass(x[10], 2000.0, name="lox"),
    )
    return BeamModel(x, mass, ei, kw.pop("ei_z", None), point_masses=pts, name="taper", **kw)


# --- frequencies -----------------------------------------------------------------------------


def test_free_free_roots_match_cited_values():
    # Blevins, Formulas for Natural Frequency and Mode Shape (1979), ch. 8, free-free beam
    np.testing.assert_allclose(_free_free_beta_l(4), [4.7300, 7.8532, 10.9956, 14.1372], atol=5e-5)


def test_uniform_free_free_frequencies_match_analytic():
    length, m, ei = 40.0, 800.0, 2.0e10
    beam = BeamModel.uniform(length, n_elements=50, mass_per_length=m, ei_y=ei, x_start=-5.0)
    modes = free_free_modes(beam, n_modes_per_plane=4, planes=("pitch",))
    exact = np.array(_free_free_beta_l(4)) ** 2 * np.sqrt(ei / (m * length**4))
    # cubic Hermite elements converge as h^4; with 50 elements all four are within 1e-5
    np.testing.assert_allclose(modes.frequencies, exact, rtol=1e-5)
    assert np.all(modes.frequencies >= exact * (1 - 1e-12))  # Rayleigh–Ritz: upper bounds


def test_frequency_error_converges_as_h_to_the_fourth():
    length, m, ei = 10.0, 3.0, 7.0e4
    exact = _free_free_beta_l(1)[0] ** 2 * np.sqrt(ei / (m * length**4))
    errs = []
    for n in (8, 16):
        beam = BeamModel.uniform(length, n_elements=n, mass_per_length=m, ei_y=ei)
        errs.append(free_free_modes(beam, n_modes_per_plane=1).frequencies[0] / exact - 1)
    assert 14.0 < errs[0] / errs[1] < 18.0  # ratio 2^4 = 16


def test_uneven_mesh_still_converges():
    length, m, ei = 10.0, 3.0, 7.0e4
    rng = np.random.default_rng(3)
    x = np.sort(np.concatenate(([0.0, length], rng.uniform(0.1, 9.9, 79))))
    modes = free_free_modes(BeamModel(x, m, ei), n_modes_per_plane=3, planes=("yaw",))
    exact = np.array(_free_free_beta_l(3)) ** 2 * np.sqrt(ei / (m * length**4))
    np.testing.assert_allclose(modes.frequencies, exact, rtol=1e-4)


def _tip_mass_determinant(lam, mu, eta):
    """Frequency determinant of a uniform free-free beam with a tip mass and rotary inertia.

    w = A(cosh βx + cos βx) + B(sinh βx + sin βx) satisfies w'' = w''' = 0 at the free end x = 0.
    At x = L a mass M and rotary inertia J give (energy variation, ω² = β⁴ EI/m)
    EI w''(L) = ω² J w'(L) and EI w'''(L) = −ω² M w(L). With λ = βL, μ = M/(mL), η = J/(mL³):
    row 1: A(ch − c) + B(sh − s) − ηλ³[A(sh − s) + B(ch + c)] = 0
    row 2: A(sh + s) + B(ch − c) + μλ[A(ch + c) + B(sh + s)] = 0.
    Divided by cosh² λ to stay finite.
    """
    ch, sh, c, s = np.cosh(lam), np.sinh(lam), np.cos(lam), np.sin(lam)
    a11 = (ch - c) - eta * lam**3 * (sh - s)
    a12 = (sh - s) - eta * lam**3 * (ch + c)
    a21 = (sh + s) + mu * lam * (ch + c)
    a22 = (ch - c) + mu * lam * (sh + s)
    return (a11 * a22 - a12 * a21) / ch**2


def test_zero_tip_mass_determinant_is_free_free_equation():
    for lam in (1.3, 4.2, 9.9):
        ch, c = np.cosh(lam), np.cos(lam)
        assert _tip_mass_determinant(lam, 0.0, 0.0) == pytest.approx((2 - 2 * ch * c) / ch**2)


@pytest.mark.parametrize("tip", ["forward", "aft"])
def test_tip_mass_and_rotary_inertia_match_frequency_equation(tip):
    length, m, ei, mu, eta = 12.0, 50.0, 3.0e6, 0.5, 0.01
    x_tip = length if tip == "forward" else 0.0
    j = eta * m * length**3
    point = PointMass(x_tip, mu * m * length, inertia=[0.0, j, j], name="tip")
    beam = BeamModel.uniform(
        length, n_elements=60, mass_per_length=m, ei_y=ei, point_masses=(point,)
    )
    modes = free_free_modes(beam, n_modes_per_plane=3)
    lam = np.array(_roots(lambda v: _tip_mass_determinant(v, mu, eta), 0.5, 12.0)[:3])
    exact = lam**2 * np.sqrt(ei / (m * length**4))
    for plane in ("pitch", "yaw"):
        _, omega = _plane_vectors(modes, plane)
        np.testing.assert_allclose(omega, exact, rtol=1e-6)


# --- invariants of the eigenproblem -------------------------------------------------------------


@pytest.mark.parametrize("n_keep", [None, 8])
def test_mass_normalised_and_stiffness_diagonal(n_keep):
    beam = _nonuniform_beam(ei_z=2.0e9)
    modes = free_free_modes(beam, n_modes_per_plane=n_keep)
    for plane in ("pitch", "yaw"):
        k, m = plane_matrices(beam, plane)
        phi, omega = _plane_vectors(modes, plane)
        eye = np.eye(omega.size)
        np.testing.assert_allclose(phi.T @ m @ phi, eye, atol=1e-12)
        # φᵀKφ in floating point carries rounding ~ε·ω²_max/(ω_i ω_j), about 1e-10 here
        scaled_k = (phi.T @ k @ phi) / np.outer(omega, omega)
        np.testing.assert_allclose(scaled_k, eye, atol=1e-8)


def test_modes_are_planar_and_have_no_axial_or_torsion_part():
    modes = free_free_modes(_nonuniform_beam(), n_modes_per_plane=5)
    for i, plane in enumerate(modes.planes):
        s = modes.shapes[i]
        assert np.all(s[:, [0, 3]] == 0.0)
        off = [TY, RZ] if plane == "pitch" else [TZ, RY]
        assert np.all(s[:, off] == 0.0)
        assert modes.labels[i].endswith("." + plane)


def test_rigid_body_modes_are_orthogonal_to_elastic_modes():
    # K annihilates w = 1 and w = x; elastic modes are then M-orthogonal to both.
    beam = _nonuniform_beam()
    k, m = plane_matrices(beam, "pitch")
    trans = np.zeros(2 * beam.n_nodes)
    trans[0::2] = 1.0
    rot = np.zeros(2 * beam.n_nodes)
    rot[0::2], rot[1::2] = beam.x, 1.0
    assert np.abs(k @ trans).max() < 1e-6 * np.abs(k).max()
    assert np.abs(k @ rot).max() < 1e-6 * np.abs(k).max() * beam.length
    phi, _ = _plane_vectors(free_free_modes(beam, n_modes_per_plane=6), "pitch")
    scale = np.sqrt(mass_properties(beam).mass)
    assert np.abs(trans @ m @ phi).max() < 1e-8 * scale
    assert np.abs(rot @ m @ phi).max() < 1e-8 * scale * beam.length


def test_forward_end_translation_is_positive():
    modes = free_free_modes(_nonuniform_beam(), n_modes_per_plane=4)
    w = np.where(
        np.array(modes.planes)[:, None] == "pitch", modes.shapes[:, :, TZ], modes.shapes[:, :, TY]
    )
    assert np.all(w[:, -1] > 0.0)


def test_keeping_n_modes_per_plane_takes_the_lowest():
    beam = _nonuniform_beam(ei_z=3.0e9)
    full = free_free_modes(beam)
    few = free_free_modes(beam, n_modes_per_plane=3)
    assert few.count == 6
    assert sorted(few.labels) == sorted(f"bend{k}.{p}" for k in (1, 2, 3) for p in ("pitch", "yaw"))
    for label, omega in zip(few.labels, few.frequencies, strict=True):
        assert omega == pytest.approx(full.frequencies[full.labels.index(label)], rel=1e-9)
    assert np.all(np.diff(few.frequencies) >= 0.0)


# --- symmetry ----------------------------------------------------------------------------------


def test_symmetric_beam_gives_equal_pairs():
    modes = free_free_modes(_nonuniform_beam(), n_modes_per_plane=5)
    pitch = modes.frequencies[0::2]
    yaw = modes.frequencies[1::2]
    np.testing.assert_allclose(pitch, yaw, rtol=1e-12)
    for k in range(5):
        assert set(modes.labels[2 * k : 2 * k + 2]) == {f"bend{k + 1}.pitch", f"bend{k + 1}.yaw"}


def test_asymmetric_stiffness_splits_the_pairs():
    # ω ∝ √EI for the same mass: ei_z = 4 ei_y doubles every yaw frequency.
    length, m, ei = 20.0, 100.0, 1.0e8
    beam = BeamModel.uniform(length, n_elements=30, mass_per_length=m, ei_y=ei, ei_z=4 * ei)
    modes = free_free_modes(beam, n_modes_per_plane=4)
    _, pitch = _plane_vectors(modes, "pitch")
    _, yaw = _plane_vectors(modes, "yaw")
    np.testing.assert_allclose(yaw, 2.0 * pitch, rtol=1e-10)
    gaps = np.diff(modes.frequencies) / modes.frequencies[1:]
    assert gaps.min() > 1e-2
    # yaw1 = 2·pitch1 lies below pitch2 = (7.8532/4.7300)²·pitch1 = 2.757·pitch1
    assert modes.labels[:3] == ("bend1.pitch", "bend1.yaw", "bend2.pitch")


def test_unequal_rotary_inertia_splits_the_pairs():
    x = np.linspace(0.0, 10.0, 21)
    p = PointMass(10.0, 50.0, inertia=[0.0, 100.0, 10.0])
    modes = free_free_modes(BeamModel(x, 10.0, 1e6, point_masses=(p,)), n_modes_per_plane=2)
    _, pitch = _plane_vectors(modes, "pitch")
    _, yaw = _plane_vectors(modes, "yaw")
    assert np.all(pitch < yaw)  # more rotary inertia in the pitch plane lowers its modes


# --- sampling ------------------------------------------------------------------------------------


def test_sampled_translation_derivative_equals_sampled_rotation():
    beam = _nonuniform_beam(ei_z=2.5e9)
    modes = free_free_modes(beam, n_modes_per_plane=4)
    d = 1e-4
    centres = np.linspace(0.3, 29.7, 37)
    stations = {}
    for i, xc in enumerate(centres):
        stations[f"s{i}"] = xc
        stations[f"s{i}-"] = xc - d
        stations[f"s{i}+"] = xc + d
    ms = sample_modes(modes, stations, body=BODY)
    plus = np.array([ms.shape(f"s{i}+") for i in range(centres.size)])
    minus = np.array([ms.shape(f"s{i}-") for i in range(centres.size)])
    mid = np.array([ms.shape(f"s{i}") for i in range(centres.size)])
    dtz = (plus[:, TZ] - minus[:, TZ]) / (2 * d)
    dty = (plus[:, TY] - minus[:, TY]) / (2 * d)
    scale = np.abs(mid[:, [RY, RZ]]).max()
    np.testing.assert_allclose(mid[:, RY], -dtz, atol=1e-6 * scale)  # ry = -dtz/dx
    np.testing.assert_allclose(mid[:, RZ], dty, atol=1e-6 * scale)  # rz = +dty/dx
    assert np.abs(dtz).max() > 0.1 * scale and np.abs(dty).max() > 0.1 * scale


def test_sampling_at_nodes_returns_node_vectors():
    beam = _nonuniform_beam()
    modes = free_free_modes(beam, n_modes_per_plane=3)
    idx = [0, 5, 13, beam.n_nodes - 1]
    stations = [Station(f"n{i}", [beam.x[i], 0.3, -0.2]) for i in idx]
    ms = sample_modes(modes, stations, body=BODY)
    np.testing.assert_allclose(
        ms.shapes, np.transpose(modes.shapes[:, idx, :], (1, 2, 0)), rtol=1e-12, atol=1e-15
    )


def test_sampling_between_nodes_uses_hermite_cubics():
    # A two-node beam: the element's cubic is the mode shape, so check against the cubic
    # through the node values and slopes, solved here as a plain 4×4 polynomial fit.
    beam = BeamModel([0.0, 2.0], 5.0, 1e4)
    modes = free_free_modes(beam, planes=("pitch",))
    xs = np.linspace(0.0, 2.0, 9)
    ms = sample_modes(modes, {f"x{i}": v for i, v in enumerate(xs)}, body=BODY)
    for j in range(modes.count):
        w0, w1 = modes.shapes[j, 0, TZ], modes.shapes[j, 1, TZ]
        s0, s1 = -modes.shapes[j, 0, RY], -modes.shapes[j, 1, RY]
        # cubic a + b x + c x² + d x³ from w(0), w'(0), w(2), w'(2)
        a = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [1, 2, 4, 8], [0, 1, 4, 12]], dtype=float)
        coef = np.linalg.solve(a, [w0, s0, w1, s1])
        w = np.polyval(coef[::-1], xs)
        slope = np.polyval(np.polyder(coef[::-1]), xs)
        np.testing.assert_allclose(ms.shapes[:, TZ, j], w, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(ms.shapes[:, RY, j], -slope, rtol=1e-12, atol=1e-14)


def test_sample_modes_builds_a_mode_set():
    modes = free_free_modes(_nonuniform_beam(), n_modes_per_plane=2)
    ms = sample_modes(modes, {"gimbal": 0.0, "imu": 22.5, "nose": 30.0}, body=BODY)
    assert isinstance(ms, ModeSet)
    assert ms.shapes.shape == (3, 6, 4)
    assert ms.stations == ("gimbal", "imu", "nose")
    assert ms.labels == modes.labels and ms.body == BODY
    np.testing.assert_array_equal(ms.damping, np.full(4, 0.005))
    np.testing.assert_array_equal(ms.frequencies, modes.frequencies)
    custom = sample_modes(modes, {"imu": 22.5}, body=BODY, damping=[0.01, 0.01, 0.02, 0.02])
    np.testing.assert_array_equal(custom.damping, [0.01, 0.01, 0.02, 0.02])


# --- mass properties ---------------------------------------------------------------------------


def test_uniform_beam_mass_properties():
    length, m, x0 = 25.0, 120.0, -4.0
    beam = BeamModel.uniform(length, n_elements=7, mass_per_length=m, ei_y=1e7, x_start=x0)
    props = mass_properties(beam)
    total = m * length
    assert props.mass == pytest.approx(total, rel=1e-14)
    np.testing.assert_allclose(props.cg, [x0 + length / 2, 0.0, 0.0], atol=1e-12)
    i_lat = total * length**2 / 12
    np.testing.assert_allclose(props.inertia, np.diag([0.0, i_lat, i_lat]), rtol=1e-13, atol=1e-9)


def test_mass_properties_with_point_masses_and_roll_inertia():
    length, m, j = 10.0, 20.0, 3.0
    tip = PointMass(10.0, 100.0, inertia=[5.0, 7.0, 9.0])
    beam = BeamModel(
        np.linspace(0.0, length, 11), m, 1e6, point_masses=(tip,), roll_inertia_per_length=j
    )
    props = mass_properties(beam)
    m_beam, m_tip = m * length, 100.0
    total = m_beam + m_tip
    x_cg = (m_beam * 5.0 + m_tip * 10.0) / total
    lateral = m_beam * length**2 / 12 + m_beam * (5.0 - x_cg) ** 2 + m_tip * (10.0 - x_cg) ** 2
    assert props.mass == pytest.approx(total)
    assert props.cg[0] == pytest.approx(x_cg)
    np.testing.assert_allclose(
        np.diag(props.inertia), [j * length + 5.0, lateral + 7.0, lateral + 9.0], rtol=1e-13
    )
    assert np.all(props.inertia[~np.eye(3, dtype=bool)] == 0.0)


@pytest.mark.parametrize("plane,axis", [("pitch", 1), ("yaw", 2)])
def test_mass_properties_equal_fem_rigid_body_masses(plane, axis):
    # Rigid translation w = 1 and rotation w = x − x_cg through the assembled FEM mass matrix.
    beam = _nonuniform_beam()
    props = mass_properties(beam)
    _, m = plane_matrices(beam, plane)
    trans = np.zeros(2 * beam.n_nodes)
    trans[0::2] = 1.0
    rot = np.zeros(2 * beam.n_nodes)
    rot[0::2], rot[1::2] = beam.x - props.cg[0], 1.0
    assert trans @ m @ trans == pytest.approx(props.mass, rel=1e-12)
    assert trans @ m @ rot == pytest.approx(0.0, abs=1e-9 * props.mass * beam.length)
    assert rot @ m @ rot == pytest.approx(props.inertia[axis, axis], rel=1e-12)


# --- model construction ---------------------------------------------------------------------------


def test_decreasing_stations_are_reversed_with_their_elements():
    beam = _nonuniform_beam()
    flipped = BeamModel(
        beam.x[::-1],
        beam.mass_per_length[::-1],
        beam.ei_y[::-1],
        point_masses=beam.point_masses,
    )
    np.testing.assert_array_equal(flipped.x, beam.x)
    np.testing.assert_array_equal(flipped.mass_per_length, beam.mass_per_length)
    a = free_free_modes(beam, n_modes_per_plane=3)
    b = free_free_modes(flipped, n_modes_per_plane=3)
    np.testing.assert_allclose(a.frequencies, b.frequencies, rtol=1e-12)
    np.testing.assert_allclose(a.shapes, b.shapes, rtol=1e-8, atol=1e-12)


def test_model_and_modes_are_frozen():
    beam = _nonuniform_beam()
    modes = free_free_modes(beam, n_modes_per_plane=2)
    for arr in (beam.x, beam.ei_y, beam.ei_z, beam.mass_per_length, modes.shapes, modes.x):
        with pytest.raises(ValueError):
            arr[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        beam.name = "other"
    assert isinstance(modes.select([1, 0]), BeamModes)
    assert modes.select([1, 0]).labels == modes.labels[1::-1]


# --- bad input ----------------------------------------------------------------------------------

X = np.linspace(0.0, 10.0, 6)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"x": [0.0]}, "at least 2"),
        ({"x": [0.0, 2.0, 2.0, 4.0, 6.0, 8.0]}, "strictly"),
        ({"x": [0.0, 2.0, 1.0, 4.0, 6.0, 8.0]}, "strictly"),
        ({"x": [0.0, 2.0, np.nan, 4.0, 6.0, 8.0]}, "finite"),
        ({"mass_per_length": [1.0, 2.0]}, r"shape \(n_elements,\) = \(5,\)"),
        ({"mass_per_length": [1.0, 2.0, 0.0, 1.0, 1.0]}, "kg/m"),
        ({"ei_y": -1.0}, "ei_y"),
        ({"ei_z": [1.0, 1.0, np.inf, 1.0, 1.0]}, "ei_z"),
        ({"roll_inertia_per_length": -1.0}, "roll_inertia_per_length"),
        ({"point_masses": (PointMass(3.0, 1.0),)}, "not at a node"),
        ({"point_masses": ("engine",)}, "PointMass"),
    ],
)
def test_bad_beam_input_raises(kwargs, match):
    args = {"x": X, "mass_per_length": 1.0, "ei_y": 1.0, **kwargs}
    with pytest.raises(ModelError, match=match):
        BeamModel(**args)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"mass": 0.0}, "mass must be > 0"),
        ({"mass": "heavy"}, "finite number"),
        ({"inertia": [1.0, 2.0]}, r"shape \(3,\)"),
        ({"inertia": [1.0, -2.0, 1.0]}, ">= 0"),
    ],
)
def test_bad_point_mass_raises(kwargs, match):
    with pytest.raises(ModelError, match=match):
        PointMass(**{"x": 0.0, "mass": 1.0, **kwargs})


def test_bad_mode_options_raise():
    beam = BeamModel(X, 1.0, 1.0)
    for n in (0, 11, 2.5):
        with pytest.raises(ModelError, match="n_modes_per_plane"):
            free_free_modes(beam, n_modes_per_plane=n)
    with pytest.raises(ModelError, match="plane"):
        free_free_modes(beam, planes=("roll",))
    with pytest.raises(ModelError, match="plane"):
        plane_matrices(beam, "xz")
    with pytest.raises(TypeError):
        free_free_modes(beam, 3)  # options are keyword-only
    with pytest.raises(TypeError):
        free_free_modes(beam, n_modes=3)


def test_bad_sampling_input_raises():
    modes = free_free_modes(BeamModel(X, 1.0, 1.0), n_modes_per_plane=2)
    with pytest.raises(ModelError, match="off the beam"):
        sample_modes(modes, {"nose": 10.5}, body=BODY)
    with pytest.raises(ModelError, match="damping"):
        sample_modes(modes, {"a": 1.0}, body=BODY, damping=-0.01)
    with pytest.raises(ModelError, match="damping"):
        sample_modes(modes, {"a": 1.0}, body=BODY, damping=[0.01, 0.02])
    with pytest.raises(ModelError, match="number"):
        sample_modes(modes, {"a": "aft"}, body=BODY)
    with pytest.raises(ModelError, match="Station"):
        sample_modes(modes, [1.0], body=BODY)
    with pytest.raises(ModelError, match="FEMBody"):
        sample_modes(modes, {"a": 1.0}, body="reduced")
    with pytest.raises(TypeError):
        sample_modes(modes, {"a": 1.0})  # body is required


def test_constrained_model_is_reported_as_not_free_free(monkeypatch):
    # Ground the aft node with a spring: the spectrum loses its rigid-body modes.
    real = beam_modes.plane_matrices

    def grounded(beam, plane):
        k, m = real(beam, plane)
        k = k.copy()
        k[0, 0] += 1e3
        return k, m

    monkeypatch.setattr(beam_modes, "plane_matrices", grounded)
    with pytest.raises(ModelError, match="free-free") as info:
        free_free_modes(BeamModel(X, 1.0, 1e3))
    assert isinstance(info.value, RocketlinError) and isinstance(info.value, ValueError)


def test_near_mechanism_is_reported_as_not_free_free():
    # One element 1e-14 times softer than the rest: a third zero-frequency mode (a hinge)
    # below the rounding level of the assembled stiffness.
    x = np.linspace(0.0, 10.0, 21)
    ei = np.full(20, 1e6)
    ei[10] = 1e-8
    with pytest.raises(ModelError, match="mechanism"):
        free_free_modes(BeamModel(x, 10.0, ei))
