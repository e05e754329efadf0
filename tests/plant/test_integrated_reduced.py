"""Integrated-body and reduced-body data of one physical vehicle, from a lumped-mass beam.

The beam (11 nodes over 40 m, uniform EI, nodal masses and rotary inertias) carries a slosh mass
m_s at node 5 and an engine (m_e, c.g. l_e aft of the gimbal node 0, I_ec about its c.g.). The
*integrated* FEM mass matrix contains both, locked (the slosh mass added at node 5, the engine as
a rigid offset body at node 0); the *reduced* FEM has neither. Both mode sets come from
``scipy.linalg.eigh`` here; the whole-vehicle mass properties come from the integrated mass
matrix.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocketlin.errors import MassMatrixError
from rocketlin.plant import MassMatrixWarning, PlantOptions, build_plant
from rocketlin.vehicle.model import Engine, FEMBody, ModeSet, Sensor, SloshState, SloshTank

from .beam import (
    add_rigid_offset_body,
    beam_stiffness,
    free_free_modes,
    lumped_mass,
    rigid_properties,
)
from .test_rigid import assert_same_poles
from .vehicles import make_vehicle

XS = np.linspace(0.0, 40.0, 11)
NAMES = tuple(f"n{i}" for i in range(11))
TANK_NODE, M_S = 5, 3000.0
M_E, L_E, I_EC = 1500.0, 0.8, 800.0
INTEGRATED, REDUCED = FEMBody(True, True), FEMBody(False, False)


def _beam(node_mass=None):
    masses = np.full(11, 8000.0) if node_mass is None else node_mass
    k = beam_stiffness(XS, 5.0e9)
    m_red = lumped_mass(masses, np.full(11, 2000.0))
    return k, m_red


def _integrated_mass(m_red, slosh_nodes=(TANK_NODE,)):
    m_int = m_red.copy()
    for node in slosh_nodes:
        m_int[2 * node, 2 * node] += M_S / len(slosh_nodes)
    return add_rigid_offset_body(m_int, 0, M_E, -L_E, I_EC)


def _modes(k, m, body, n=None):
    w, vec = free_free_modes(k, m)
    if n is not None:
        w, vec = w[:n], vec[:, :n]
    shapes = np.zeros((11, 6, w.size))
    shapes[:, 2, :] = -vec[0::2]  # tz = −w
    shapes[:, 4, :] = vec[1::2]  # ry = dw/dx
    return ModeSet(
        w, np.zeros(w.size), NAMES, shapes, tuple(f"b{i + 1}" for i in range(w.size)), body
    )


def _vehicle(modes, whole, *, thrust=0.0, drag=0.0, n_alpha=0.0):
    mass, cg, i_yy = whole
    a_x = (thrust - drag) / mass
    length = a_x / 9.0 if a_x > 0 else 1.0
    return make_vehicle(
        mass=mass,
        cg=(cg, 0, 0),
        inertia=np.diag([1e5, i_yy, i_yy]),
        engines=(Engine("e1", "n0", np.zeros(3), M_E, L_E, I_EC + M_E * L_E**2),),
        thrust={"e1": thrust},
        drag=drag,
        n_alpha=n_alpha,
        tanks=(SloshTank("lox", f"n{TANK_NODE}", np.array([XS[TANK_NODE], 0, 0])),),
        slosh=(SloshState("lox", M_S, np.array([XS[TANK_NODE], 0, 0]), 3.0, 0.0, length),),
        sensors=(Sensor("gyro", "rate_gyro", "n3", np.array([XS[3], 0, 0])),),
        rate_blend={},
        modes=modes,
        fem_body=modes.body,
        stations={n: (x, 0, 0) for n, x in zip(NAMES, XS, strict=True)},
    )


@pytest.fixture(scope="module")
def beam():
    k, m_red = _beam()
    m_int = _integrated_mass(m_red)
    return k, m_red, m_int, rigid_properties(XS, m_int)


def _pair(beam, n=None, **loads):
    k, m_red, m_int, whole = beam
    vi = _vehicle(_modes(k, m_int, INTEGRATED, n), whole, **loads)
    vr = _vehicle(_modes(k, m_red, REDUCED, n), whole, **loads)
    return vi, vr


@pytest.mark.parametrize("engine", ["prescribed", "torque"])
def test_all_modes_give_identical_poles_without_axial_loads(beam, engine):
    """With every mode kept both formulations span the same configuration space and have the
    same kinetic and strain energy, so without axial loads their poles agree to round-off."""
    vi, vr = _pair(beam)
    opts = PlantOptions(engine=engine)
    pi = build_plant(vi, vi.slices[0], options=opts)
    pr = build_plant(vr, vr.slices[0], options=opts)
    assert pi.formulation["body"] == "integrated" and pr.formulation["body"] == "reduced"
    assert_same_poles(pi.poles(), pr.poles(), rtol=1e-8)


def test_reduced_formulation_matches_the_nodal_model(beam):
    """Independent check: the nodal beam with the slosh mass on a spring at node 5 (DOFs
    w, θ per node and ζ) and the engine locked, ``K x = ω² M x`` solved densely."""
    k, m_red, _, _ = beam
    n = k.shape[0]
    m_phys = np.zeros((n + 1, n + 1))
    m_phys[:n, :n] = add_rigid_offset_body(m_red, 0, M_E, -L_E, I_EC)
    iw = 2 * TANK_NODE
    m_phys[iw, iw] += M_S
    m_phys[iw, n] = m_phys[n, iw] = m_phys[n, n] = M_S
    k_phys = np.zeros((n + 1, n + 1))
    k_phys[:n, :n] = k
    k_phys[n, n] = M_S * 9.0
    lam = np.linalg.eigvals(np.linalg.solve(m_phys, k_phys)).real
    expected = np.sort(np.sqrt(lam[lam > 1e-6]))
    _, vr = _pair(beam)
    poles = build_plant(vr, vr.slices[0]).poles()
    freqs = np.sort(poles.imag[poles.imag > 1e-6])
    np.testing.assert_allclose(freqs, expected, rtol=1e-9)


@pytest.mark.parametrize("engine", ["prescribed", "torque"])
@pytest.mark.parametrize("slosh", ["spring", "pendulum"])
def test_loaded_vehicle_agrees_within_model_error(beam, engine, slosh):
    """With thrust, drag and aerodynamics the formulations differ only by terms the model
    neglects: the geometric stiffness of the axial load on the elastic body (the body's axial
    shortening) and lumped aerodynamics. Both depend on which mean axes the rigid coordinates
    follow — the integrated or the reduced body's — so the agreement is to that order
    (≈ T·σ²-sized terms, here below 10⁻³ relative), not to round-off."""
    vi, vr = _pair(beam, thrust=2.0e6, drag=1.0e5, n_alpha=2.0e6)
    opts = PlantOptions(engine=engine, slosh=slosh)
    assert_same_poles(
        build_plant(vi, vi.slices[0], options=opts).poles(),
        build_plant(vr, vr.slices[0], options=opts).poles(),
        rtol=1e-3,
    )


def test_truncated_models_converge_to_the_full_one(beam):
    """Truncation error: the slosh and first two bending poles of both formulations approach
    the all-mode poles as modes are added."""

    def low_poles(v):
        p = build_plant(v, v.slices[0]).poles()
        return np.sort(p.imag[p.imag > 1e-6])[:3]

    full = low_poles(_pair(beam)[0])
    errors = {}
    for n in (2, 4, 8):
        vi, vr = _pair(beam, n)
        errors[n] = [np.max(np.abs(low_poles(v) / full - 1)) for v in (vi, vr)]
    for f in range(2):
        assert errors[2][f] > errors[4][f] > errors[8][f]
        assert errors[4][f] < 1e-4


def test_integrated_formulation_with_too_many_modes_is_not_positive_definite():
    r"""Constructed case: the integrated FEM spreads the slosh mass over nodes 4–6 (as the
    propellant of a tank is spread), with light structure there, while the slosh model puts all
    of m_s at node 5. With prescribed engines the free coordinates are (z, θ, η₁…η_n, ζ) and

        M = [[diag(m, I, 1…1), m_s v], [m_s vᵀ, m_s]],   v = (1, x_s, φ₁(x_s) … φ_n(x_s))

    whose Schur complement on ζ is m_s (1 − m_s (1/m + x_s²/I + Σ_{i≤n} φ_i²)). With all modes
    the bracket tends to m_s (M_FEM⁻¹)₅₅ = m_s / (nodal mass at 5) > 1: the matrix loses
    definiteness at the first n where the partial sum exceeds 1 (predicted here from the mode
    data, independently of the builder)."""
    masses = np.full(11, 8000.0)
    masses[4:7] = 500.0
    k, m_red = _beam(masses)
    m_int = _integrated_mass(m_red, slosh_nodes=(4, 5, 6))
    whole = rigid_properties(XS, m_int)
    mass, cg, i_yy = whole
    _, vec = free_free_modes(k, m_int)
    phi_s = vec[2 * TANK_NODE]
    partial = M_S * (1 / mass + (XS[TANK_NODE] - cg) ** 2 / i_yy + np.cumsum(phi_s**2))
    n_star = int(np.argmax(partial > 1.0)) + 1
    assert partial[-1] > 1.0 and 1 < n_star < phi_s.size
    ok = _vehicle(_modes(k, m_int, INTEGRATED, n_star - 1), whole)
    build_plant(ok, ok.slices[0])
    bad = _vehicle(_modes(k, m_int, INTEGRATED, n_star), whole)
    with pytest.raises(
        MassMatrixError, match=rf"slice 'test' \(t = 60 s\).*{n_star} bending modes"
    ):
        build_plant(bad, bad.slices[0])
    with pytest.warns(MassMatrixWarning, match=f"{n_star} bending modes"):
        plant = build_plant(bad, bad.slices[0], options=PlantOptions(mass_matrix_check="warn"))
    assert plant.n_modes == n_star
    # the reduced-body data of the same vehicle stay positive definite with every mode
    red = _vehicle(_modes(k, m_red, REDUCED), whole)
    assert build_plant(red, red.slices[0]).n_modes == 20
