"""Mode tracking with the MAC: invariants, the heavy launcher's FEM over the whole flight, crossings.

The truth comes from the beam FEM itself: each bending plane is a Sturm–Liouville problem whose
modes never cross each other, so the FEM's per-plane label ``bend<k>.<plane>`` *is* the physical
identity of a mode. The tracker is handed every delivery with its modes shuffled, signs flipped
and labels removed, and must put each physical mode on its own track with a consistent sign.
"""

from __future__ import annotations

import importlib.util
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from rocketlin.errors import VehicleDataError
from rocketlin.simulation import beam_delivery, beam_mass_weight
from rocketlin.structures import BeamModel, free_free_modes
from rocketlin.vehicle import FEMBody, ModeSet
from rocketlin.vehicle.tracking import (
    ModeDelivery,
    ModeTrackingWarning,
    TrackingOptions,
    align_mode_set,
    mac_matrix,
    track_mode_sets,
    track_modes,
)

ROOT = Path(__file__).resolve().parents[2]
STAGING = 147.0


def _generator():
    spec = importlib.util.spec_from_file_location(
        "make_heavy_tracking", ROOT / "vehicles" / "make_heavy_launcher.py"
    )
    gen = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = gen  # the script's dataclasses need their module registered
    try:
        spec.loader.exec_module(gen)
    finally:
        del sys.modules[spec.name]
    return gen


@pytest.fixture(scope="module")
def heavy_fem():
    """(times, beams, beam modes) of the heavy launcher's reduced-body FEM across the flight."""
    gen = _generator()
    traj = gen.trajectory()
    times = [0.0, 35.0, 70.0, 105.0, 140.0, 150.0, 200.0, 250.0, 300.0, 340.0, 380.0, 420.0, 470.0]
    beams, modes = [], []
    for t in times:
        p = traj(t)
        a_x = (sum(p.thrust_per_engine.values()) - p.drag) / gen.total_mass(t)
        beam, _slosh = gen.beam_at(t, a_x)
        beams.append(beam)
        modes.append(free_free_modes(beam, n_modes_per_plane=8))
    return times, beams, modes


def _scrambled(delivery: ModeDelivery, rng) -> tuple[ModeDelivery, list[str], np.ndarray]:
    """The delivery with modes shuffled, signs flipped, labels anonymised; truth labels, flips."""
    perm = rng.permutation(delivery.count)
    flips = rng.choice([-1.0, 1.0], delivery.count)
    out = ModeDelivery(
        t=delivery.t,
        frequencies=delivery.frequencies[perm],
        shapes=delivery.shapes[:, :, perm] * flips,
        points=delivery.points,
        labels=tuple(f"m{i}" for i in range(delivery.count)),
        mass=delivery.mass,
    )
    return out, [delivery.labels[i] for i in perm], flips


# --------------------------------------------------------------------------- MAC invariants
def test_mac_is_one_for_proportional_and_zero_for_orthogonal_shapes():
    rng = np.random.default_rng(3)
    a = rng.standard_normal((30, 4))
    q, _ = np.linalg.qr(a)
    mac = mac_matrix(q, np.column_stack([-3.0 * q[:, 0], 0.5 * q[:, 1], q[:, 2], -q[:, 3]]))
    np.testing.assert_allclose(mac, np.eye(4), atol=1e-12)
    b = rng.standard_normal((30, 3))
    np.testing.assert_allclose(mac_matrix(a, b), mac_matrix(b, a).T, rtol=1e-12)
    # against the definition, entry by entry, with a full SPD weight
    m = rng.standard_normal((30, 30))
    w = m @ m.T + 30 * np.eye(30)
    got = mac_matrix(a, b, weight=w)
    for i in range(4):
        for j in range(3):
            want = (a[:, i] @ w @ b[:, j]) ** 2 / (
                (a[:, i] @ w @ a[:, i]) * (b[:, j] @ w @ b[:, j])
            )
            assert got[i, j] == pytest.approx(want, rel=1e-12)


def test_mass_weighted_auto_mac_of_beam_modes_is_the_identity(heavy_fem):
    """Mass-normalised FEM modes are M-orthonormal: the weighted auto-MAC is I, φᵀWφ = 1."""
    _times, beams, modes = heavy_fem
    d = beam_delivery(0.0, beams[0], modes[0])
    phi = np.asarray(d.shapes).reshape(-1, d.count)
    w = beam_mass_weight(beams[0])
    np.testing.assert_allclose(phi.T @ w @ phi, np.eye(d.count), atol=1e-8)
    np.testing.assert_allclose(mac_matrix(phi, phi, weight=w), np.eye(d.count), atol=1e-12)


# --------------------------------------------------------------------------- heavy launcher
def test_heavy_launcher_whole_flight_keeps_each_physical_mode_on_its_track(heavy_fem):
    times, beams, modes = heavy_fem
    rng = np.random.default_rng(7)
    dels, truth, flips = [], [], []
    for t, beam, m in zip(times, beams, modes, strict=True):
        d, labels, f = _scrambled(beam_delivery(t, beam, m), rng)
        dels.append(d)
        truth.append(labels)
        flips.append(f)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModeTrackingWarning)  # no poor or ambiguous match
        tracks = track_modes(dels, options=TrackingOptions(breaks=(STAGING,)))
    n1 = sum(t < STAGING for t in times)
    assert tracks.segments == ((0, n1 - 1), (n1, len(times) - 1))
    assert tracks.weighting == ("mass",) * (n1 - 1) + ("break",) + ("mass",) * (len(times) - n1 - 1)
    assert tracks.count == 2 * 16  # 16 modes per stage, every one followed through its stage
    assert not tracks.ambiguities
    for tr in range(tracks.count):
        ks = np.flatnonzero(tracks.index[:, tr] >= 0)
        seg = tracks.segment_of(int(ks[0]))
        assert list(ks) == list(range(tracks.segments[seg][0], tracks.segments[seg][1] + 1))
        physical = {truth[k][tracks.index[k, tr]] for k in ks}
        assert len(physical) == 1, f"track {tracks.labels[tr]} mixes modes {physical}"
        # sign: the FEM's own convention is consistent, so track sign × random flip is constant
        rel = {float(tracks.sign[k, tr] * flips[k][tracks.index[k, tr]]) for k in ks}
        assert len(rel) == 1
    # the reported MAC matrices are the full cross-MACs of consecutive deliveries
    assert tracks.mac_matrices[0].shape == (16, 16)
    assert np.all(tracks.mac[1:n1][tracks.index[1:n1] >= 0] >= 0.6)


def test_a_constructed_frequency_crossing_keeps_each_mode_on_its_own_track(heavy_fem):
    """Yaw-plane stiffness falls while the principal axes turn: yaw modes cross pitch modes.

    The beam at t = 70 s is solved with EI_z = s·EI_y for s from 1 down to 0.15 (yaw
    frequencies ∝ √s), and its section principal axes turn by 6° per delivery about x (a skewed
    beam: each mode then moves in both y and z and cross-plane MACs between deliveries are not
    zero). Yaw bend2 passes below pitch bend1 and yaw bend3 below pitch bend2: frequency order
    is no guide, the shapes are.
    """
    _times, beams, _modes = heavy_fem
    base = beams[2]
    scales = np.geomspace(1.0, 0.15, 7)
    dels, truth, flips, orders = [], [], [], []
    rng = np.random.default_rng(11)
    w = beam_mass_weight(base)
    for k, s in enumerate(scales):
        beam = BeamModel(
            x=base.x,
            mass_per_length=base.mass_per_length,
            ei_y=base.ei_y,
            ei_z=s * np.asarray(base.ei_y),
            point_masses=base.point_masses,
            name=f"skewed s={s:.3f}",
        )
        m = free_free_modes(beam, n_modes_per_plane=8)
        phi = _rotate_about_x(np.transpose(m.shapes, (1, 2, 0)), np.deg2rad(6.0 * k))
        d = ModeDelivery(
            t=float(k),
            frequencies=m.frequencies,
            shapes=phi,
            points=tuple(m.x),
            labels=m.labels,
            mass=w,
        )
        orders.append(list(m.labels))  # frequency order
        sd, labels, f = _scrambled(d, rng)
        dels.append(sd)
        truth.append(labels)
        flips.append(f)
    # the frequency order really changes: yaw bend2 starts above pitch bend1 and ends below it
    assert orders[0].index("bend2.yaw") > orders[0].index("bend1.pitch")
    assert orders[-1].index("bend2.yaw") < orders[-1].index("bend1.pitch")
    assert orders[-1].index("bend3.yaw") < orders[-1].index("bend2.pitch")
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModeTrackingWarning)
        tracks = track_modes(dels)
    assert tracks.count == 16
    for tr in range(tracks.count):
        physical = {truth[k][tracks.index[k, tr]] for k in range(len(scales))}
        assert len(physical) == 1, physical
        assert (
            len(
                {
                    float(tracks.sign[k, tr] * flips[k][tracks.index[k, tr]])
                    for k in range(len(scales))
                }
            )
            == 1
        )
    # the yaw tracks' frequencies follow √s; the pitch ones stay put
    yaw1 = next(i for i in range(16) if truth[0][tracks.index[0, i]] == "bend1.yaw")
    np.testing.assert_allclose(
        tracks.frequencies[:, yaw1] / tracks.frequencies[0, yaw1], np.sqrt(scales), rtol=1e-6
    )


def _rotate_about_x(shapes: np.ndarray, angle: float) -> np.ndarray:
    """Turn (n_points, 6, n_modes) shapes about body x (translations and rotations alike)."""
    c, s = np.cos(angle), np.sin(angle)
    r = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    out = np.array(shapes)
    out[:, 0:3] = np.einsum("ij,pjm->pim", r, shapes[:, 0:3])
    out[:, 3:6] = np.einsum("ij,pjm->pim", r, shapes[:, 3:6])
    return out


# --------------------------------------------------------------------------- warnings
def _two_mode_deliveries(angle_deg: float):
    rng = np.random.default_rng(5)
    q, _ = np.linalg.qr(rng.standard_normal((12, 2)))
    a = q.reshape(2, 6, 2)
    c, s = np.cos(np.deg2rad(angle_deg)), np.sin(np.deg2rad(angle_deg))
    mixed = np.stack([c * q[:, 0] + s * q[:, 1], -s * q[:, 0] + c * q[:, 1]], axis=1)
    d0 = ModeDelivery(
        t=10.0,
        frequencies=[20.0, 21.0],
        shapes=a,
        points=("p", "q"),
        labels=("A", "B"),
        mass=np.ones((2, 6)),
    )
    d1 = ModeDelivery(
        t=20.0,
        frequencies=[20.5, 21.2],
        shapes=mixed.reshape(2, 6, 2),
        points=("p", "q"),
        labels=("A2", "B2"),
        mass=np.ones((2, 6)),
    )
    return d0, d1


def test_an_ambiguous_match_warns_naming_the_modes_and_times():
    d0, d1 = _two_mode_deliveries(40.0)  # MAC cos²40° = 0.587 against sin²40° = 0.413
    with pytest.warns(ModeTrackingWarning) as record:
        tracks = track_modes([d0, d1], options=TrackingOptions(min_mac=0.5, ambiguity=0.2))
    messages = [str(w.message) for w in record]
    assert all("between t = 10 s and t = 20 s" in m for m in messages)
    assert any("'A' → 'A2'" in m and "'B2' competes" in m for m in messages)
    assert {a.reason for a in tracks.ambiguities} == {"ambiguous"}
    amb = tracks.ambiguities[0]
    assert amb.matched_mac == pytest.approx(np.cos(np.deg2rad(40.0)) ** 2, rel=1e-9)
    assert amb.rival_mac == pytest.approx(np.sin(np.deg2rad(40.0)) ** 2, rel=1e-9)
    assert tracks.count == 2  # kept on their tracks


def test_a_poor_match_ends_the_track_and_starts_a_new_one():
    d0, d1 = _two_mode_deliveries(45.0)  # MAC 0.5 for every pair: below min_mac
    with pytest.warns(ModeTrackingWarning, match="below the threshold"):
        tracks = track_modes([d0, d1])
    assert tracks.count == 4
    assert {a.reason for a in tracks.ambiguities} == {"poor"}
    quiet = track_modes([d0, d1], options=TrackingOptions(warn=False))
    assert len(quiet.ambiguities) == 2


def test_modes_of_different_kinds_never_match():
    shapes = np.eye(6).reshape(1, 6, 6)[:, :, :2]
    d0 = ModeDelivery(
        t=0.0,
        frequencies=[3.0, 20.0],
        shapes=shapes,
        points=("p",),
        labels=("slosh", "bend"),
        kinds=("slosh:lox", "bending"),
    )
    d1 = ModeDelivery(
        t=1.0,
        frequencies=[3.1, 20.0],
        shapes=shapes[:, :, ::-1],
        points=("p",),
        labels=("bend", "slosh"),
        kinds=("slosh:lox", "bending"),
    )
    # shapes say: d0 'slosh' ↔ d1 'slosh'; but kinds forbid it, so both tracks end
    with pytest.warns(ModeTrackingWarning):
        tracks = track_modes([d0, d1])
    assert tracks.count == 4


def test_align_mode_set_reorders_flips_and_renames():
    rng = np.random.default_rng(2)
    shapes = rng.standard_normal((3, 6, 3))
    body = FEMBody(includes_slosh=False, includes_engines=False)
    ms0 = ModeSet(
        np.array([10.0, 20.0, 30.0]),
        np.full(3, 0.01),
        ("a", "b", "c"),
        shapes,
        ("x1", "x2", "x3"),
        body,
    )
    perm, sgn = [2, 0, 1], np.array([1.0, -1.0, -1.0])
    ms1 = ModeSet(
        ms0.frequencies[perm],
        ms0.damping[perm],
        ms0.stations,
        shapes[:, :, perm] * sgn,
        ("y1", "y2", "y3"),
        body,
    )
    tracks = track_mode_sets([0.0, 1.0], [ms0, ms1])
    aligned = align_mode_set(ms1, tracks, 1)
    assert aligned.labels == ms0.labels
    np.testing.assert_allclose(aligned.shapes, ms0.shapes, atol=1e-14)
    np.testing.assert_allclose(aligned.frequencies, ms0.frequencies)


def test_bad_input_is_reported():
    shapes = np.ones((1, 6, 1))
    d = ModeDelivery(t=1.0, frequencies=[1.0], shapes=shapes, points=("p",), labels=("m",))
    e = ModeDelivery(t=0.5, frequencies=[1.0], shapes=shapes, points=("q",), labels=("m",))
    with pytest.raises(VehicleDataError, match="must increase"):
        track_modes([d, e])
    f = ModeDelivery(t=2.0, frequencies=[1.0], shapes=shapes, points=("q",), labels=("m",))
    with pytest.raises(VehicleDataError, match="share no point"):
        track_modes([d, f])
    assert track_modes([d, f], options=TrackingOptions(breaks=(1.5,))).count == 2
    with pytest.raises(VehicleDataError, match=r"\(6, 6\) matrix"):
        ModeDelivery(
            t=0.0,
            frequencies=[1.0],
            shapes=shapes,
            points=("p",),
            labels=("m",),
            mass=np.ones((3, 3)),
        )
