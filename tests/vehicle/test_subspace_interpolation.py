"""Degenerate pairs in any basis, unmatched modes, rank-labelled crossings: one interpolation rule.

An axisymmetric vehicle's pitch and yaw bending modes have equal frequencies; a FEM may deliver
any rotation of each pair (an equally valid eigenbasis). The interpolated slice must not depend
on which rotation was delivered: same frequencies, same loop L(jω) (for a degenerate pair the
loop sees Φ·Φᵀ, invariant under the rotation), same margins. References: invariance (any
rotation Q of a degenerate eigenbasis is an eigenbasis) and the unrotated delivery itself.
"""

from __future__ import annotations

import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rocketlin.analysis import prepare_loop, slice_margins
from rocketlin.design import interpolate_slice as design_interpolate_slice
from rocketlin.errors import ModelError, VehicleDataError
from rocketlin.loops import tvc_loop
from rocketlin.vehicle import FEMBody, ModeSet, load_vehicle
from rocketlin.vehicle.interpolation import interpolate_slice, slice_interpolator
from rocketlin.vehicle.tracking import ModeTrackingWarning, TrackingOptions

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"
OMEGA = np.geomspace(0.05, 300.0, 400)
ANGLES = (0.0, 10.0, 22.5, 30.0, 45.0, 60.0, 67.5, 80.0, 90.0)


@pytest.fixture(scope="module")
def quick():
    return load_vehicle(QUICKSTART)


def _rotate_pairs(ms: ModeSet, angle_deg: float) -> ModeSet:
    """Each (bendN.pitch, bendN.yaw) pair delivered in a basis turned by ``angle_deg``."""
    c, s = np.cos(np.deg2rad(angle_deg)), np.sin(np.deg2rad(angle_deg))
    shapes = np.array(ms.shapes)
    for n in (1, 2):
        i, j = ms.labels.index(f"bend{n}.pitch"), ms.labels.index(f"bend{n}.yaw")
        assert ms.frequencies[i] == pytest.approx(ms.frequencies[j], rel=1e-12)
        pi, pj = ms.shapes[:, :, i], ms.shapes[:, :, j]
        shapes[:, :, i] = c * pi + s * pj
        shapes[:, :, j] = -s * pi + c * pj
    return replace(ms, shapes=shapes, labels=tuple(f"m{k + 1}" for k in range(ms.count)))


def _with_rotated_slice(v, k: int, angle: float):
    slices = list(v.slices)
    slices[k] = replace(slices[k], modes=_rotate_pairs(slices[k].modes, angle))
    return replace(v, slices=tuple(slices))


def _loop_response(v, s, axis="pitch"):
    loop = tvc_loop(v, s, axis=axis)
    return prepare_loop(loop.system).response(OMEGA)


WEIGHTS = (0.15, 0.6, 0.9)  # interpolation weights checked (not only the middle)


@pytest.mark.parametrize("k_rot", [0, 1])
def test_rotated_degenerate_pairs_give_the_same_interpolated_slice_and_loop(quick, k_rot):
    """Slice ``k_rot`` delivered with its pairs turned by 0°…90°: frequencies and the pitch and
    yaw loops' L(jω) at weights 0.15, 0.6 and 0.9 between slices 0 and 1, and the margins at
    0.6, are those of the plain delivery."""
    times = [(1 - w) * quick.slices[0].t + w * quick.slices[1].t for w in WEIGHTS]
    t = times[1]
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModeTrackingWarning)  # no poor or ambiguous match
        plain = slice_interpolator(quick)
        refs = {tt: plain.at(tt) for tt in times}
    ref = refs[t]
    assert ref.modes.count == 4
    ref_l = {
        (tt, ax): _loop_response(quick, refs[tt], ax) for tt in times for ax in ("pitch", "yaw")
    }
    ref_m = slice_margins(quick, ref, axis="pitch").report
    for angle in ANGLES:
        v = _with_rotated_slice(quick, k_rot, angle)
        with warnings.catch_warnings():
            warnings.simplefilter("error", ModeTrackingWarning)
            interp = slice_interpolator(v)
            got = {tt: interp.at(tt) for tt in times}
        s = got[t]
        for tt in times:
            assert interp.notes(tt) == ()
            assert got[tt].modes.count == 4, angle
            np.testing.assert_allclose(
                np.sort(got[tt].modes.frequencies), np.sort(refs[tt].modes.frequencies), rtol=1e-12
            )
            for ax in ("pitch", "yaw"):
                # rtol 1e-8: measured 5e-9 (rotated liftoff slice, any weight; 4e-13 with the
                # max-q slice rotated) — round-off through the rotated basis; a basis that is
                # not aligned (Procrustes replaced by I) is off by O(1)
                want = ref_l[(tt, ax)]
                np.testing.assert_allclose(
                    _loop_response(v, got[tt], ax), want, rtol=1e-8, atol=1e-12 * np.abs(want).max()
                )
        rep = slice_margins(v, s, axis="pitch").report
        assert rep.stable == ref_m.stable
        np.testing.assert_allclose(rep.delay_margin, ref_m.delay_margin, rtol=1e-7)
        np.testing.assert_allclose(
            np.sort(rep.gain_margins_db), np.sort(ref_m.gain_margins_db), rtol=1e-7, atol=1e-9
        )


def test_rotated_pairs_in_both_slices_and_at_the_slice_times(quick):
    """Both neighbours rotated, by different angles: the slices themselves and the blend."""
    v = _with_rotated_slice(_with_rotated_slice(quick, 1, 45.0), 2, 70.0)
    interp = slice_interpolator(v)
    ref = slice_interpolator(quick)
    for t in (quick.slices[1].t, 50.0, quick.slices[2].t):
        want = _loop_response(quick, ref.at(t))
        np.testing.assert_allclose(
            _loop_response(v, interp.at(t)), want, rtol=1e-9, atol=1e-12 * np.abs(want).max()
        )


def test_without_subspace_matching_the_rotated_pair_is_lost_and_flagged(quick):
    """The failure the subspace rule fixes: MAC one mode at a time cannot match a 45° pair
    (every MAC is ½); the modes are then kept from the nearer slice and flagged, never dropped."""
    v = _with_rotated_slice(quick, 1, 45.0)
    with pytest.warns(ModeTrackingWarning, match="below the threshold"):
        interp = slice_interpolator(v, options=TrackingOptions(cluster_tol=0.0))
    t = 10.0  # nearer slice 0
    with pytest.warns(ModeTrackingWarning, match="no match"):
        s = interp.at(t)
    assert s.modes.count == 4 and "FLAGGED" in s.modes.source
    assert any("kept with the nearer slice" in n for n in interp.notes(t))


def _unmatched_vehicle(quick):
    """Slice 1's bend2.pitch replaced by a shape sharing nothing with slice 0's modes."""
    s0, s1 = quick.slices[0], quick.slices[1]
    ms = s1.modes
    j = ms.labels.index("bend2.pitch")
    shapes = np.array(ms.shapes)
    local = np.zeros_like(shapes[:, :, j])
    local[:, 0] = np.linspace(1.0, -1.0, local.shape[0]) * 1e-3  # axial: no bending content
    shapes[:, :, j] = local
    freqs = np.array(ms.frequencies)
    freqs[j] = 140.0
    s1 = replace(s1, modes=replace(ms, shapes=shapes, frequencies=freqs))
    return replace(quick, slices=(s0, s1, *quick.slices[2:]))


def test_an_unmatched_mode_is_kept_from_the_nearer_slice_and_flagged(quick):
    v = _unmatched_vehicle(quick)
    with pytest.warns(ModeTrackingWarning, match="below the threshold"):
        interp = slice_interpolator(v)
    s0, s1 = v.slices[0], v.slices[1]
    for w in (0.2, 0.5, 0.8):
        t = s0.t + w * (s1.t - s0.t)
        with pytest.warns(ModeTrackingWarning, match="no match"):
            s = interp.at(t)
        near = s0 if w <= 0.5 else s1
        # at least as rich as the poorer neighbour: nothing disappears
        assert s.modes.count >= min(s0.modes.count, s1.modes.count)
        assert s.modes.count == 4
        assert "FLAGGED" in s.modes.source
        # the kept mode carries the nearer slice's own frequency
        lone = near.modes.frequencies[near.modes.labels.index("bend2.pitch")]
        assert np.min(np.abs(s.modes.frequencies - lone)) < 1e-6 * lone
        assert interp.notes(t)
    # the user's other choice: a clear error naming the modes and the slices
    strict = slice_interpolator(v, unmatched="raise", options=TrackingOptions(warn=False))
    with pytest.raises(VehicleDataError, match="bend2.pitch.*no match"):
        strict.at(0.5 * (s0.t + s1.t))
    assert strict.at(s1.t).modes.count == 4  # the delivered slices themselves stay available


def test_rank_labelled_crossing_design_and_vehicle_agree_on_the_true_slice(quick):
    """Two modes swap frequency order between slices, both deliveries label by rank (mode1,
    mode2 — what a punch file gives). Truth at weight w: the mode going 20 → 40 rad/s is at
    20 + 20w (30 at the mid-time), the one going 30 → 25 at 30 − 5w (27.5), each with its own
    damping and shape; the design mid-points and the vehicle interpolation must give that same
    slice at every weight, through the crossing (w = 0.4) included."""
    s0, s1 = quick.slices[0], quick.slices[1]
    body = FEMBody(includes_slosh=False, includes_engines=False)
    stations = s0.modes.stations
    rng = np.random.default_rng(4)
    q, _ = np.linalg.qr(rng.standard_normal((6 * len(stations), 2)))
    shapes = q.reshape(len(stations), 6, 2) * 1e-3
    m0 = ModeSet(np.array([20.0, 30.0]), np.array([0.01, 0.02]), stations, shapes,
                 ("mode1", "mode2"), body)  # fmt: skip
    m1 = ModeSet(np.array([25.0, 40.0]), np.array([0.02, 0.01]), stations,
                 np.stack([-shapes[:, :, 1], shapes[:, :, 0]], axis=2), ("mode1", "mode2"),
                 body)  # fmt: skip
    v = replace(quick, slices=(replace(s0, modes=m0), replace(s1, modes=m1)))
    # w = 0.4 is the crossing itself (both at 28 rad/s); 0.1 and 0.25 before it, 0.5 … 0.9 after
    for w in (0.1, 0.25, 0.4, 0.5, 0.75, 0.9):
        t = (1 - w) * s0.t + w * s1.t
        a = interpolate_slice(v, t)
        b = design_interpolate_slice(v, t)
        up, down = 20.0 + 20.0 * w, 30.0 - 5.0 * w  # the true tracks: 20 → 40 and 30 → 25 rad/s
        for s in (a, b):
            for omega, zeta, shape in ((up, 0.01, shapes[:, :, 0]), (down, 0.02, shapes[:, :, 1])):
                # the mode with this track's damping is the track (frequencies may coincide)
                k = int(np.argmin(np.abs(s.modes.damping - zeta)))
                assert s.modes.frequencies[k] == pytest.approx(omega, rel=1e-12), (w, omega)
                assert s.modes.damping[k] == pytest.approx(zeta, rel=1e-12)
                np.testing.assert_allclose(np.abs(s.modes.shapes[:, :, k]), np.abs(shape),
                                           atol=1e-15)  # fmt: skip
        np.testing.assert_array_equal(a.modes.frequencies, b.modes.frequencies)
        np.testing.assert_array_equal(a.modes.shapes, b.modes.shapes)
        np.testing.assert_allclose(_loop_response(v, a), _loop_response(v, b), rtol=1e-12)


def test_design_layer_reports_configuration_changes_as_model_errors(quick):
    v = _unmatched_vehicle(quick)
    with pytest.raises(ModelError, match="outside"):
        design_interpolate_slice(v, 500.0)
