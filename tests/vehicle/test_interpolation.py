"""Slices between deliveries: interpolation along tracked modes and the trajectory; events; grids.

Reference: the heavy launcher's generator (``vehicles/make_heavy_launcher.py``) writes a vehicle
whose slices are solved from the beam FEM at the times we choose, so the slice at a time between
two deliveries can be computed *directly* from the FEM and compared with the interpolated one.

Stated tolerances for deliveries 10 s apart (60 s and 70 s, around the transonic regime),
compared at the midpoint 65 s:

- bending frequencies: 0.5 % (measured ≤ 0.4 %), shapes at the stations: 2.5 % of the shape's
  norm (measured ≤ 1.3 %);
- total mass exact (propellant burns linearly), c.g. 3 cm, inertia 0.2 %;
- q̄ 2 %, N_α 5 % and the centre of pressure 0.5 m (their time histories curve through the
  transonic C_Nα peak and c.p. shift), slosh frequencies 1 %, slosh masses 0.1 %.
"""

from __future__ import annotations

import importlib.util
import sys
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rocketlin.errors import VehicleDataError
from rocketlin.frames import Frame
from rocketlin.vehicle import FEMBody, ModeSet, load_vehicle, slice_summary
from rocketlin.vehicle.interpolation import (
    event_slices,
    flight_events,
    grid_slices,
    interpolate_slice,
    slice_interpolator,
)
from rocketlin.vehicle.tracking import ModeTrackingWarning, track_mode_sets

ROOT = Path(__file__).resolve().parents[2]
# the stage-2 slices share only 7 stations: the unweighted station MAC of their high modes is
# flagged as ambiguous (rightly); those warnings are not what these tests look at
QUIET = pytest.mark.filterwarnings("ignore::rocketlin.vehicle.tracking.ModeTrackingWarning")
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"
T_A, T_M, T_B = 60.0, 65.0, 70.0


def _generator():
    spec = importlib.util.spec_from_file_location(
        "make_heavy_interp", ROOT / "vehicles" / "make_heavy_launcher.py"
    )
    gen = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = gen  # the script's dataclasses need their module registered
    try:
        spec.loader.exec_module(gen)
    finally:
        del sys.modules[spec.name]
    return gen


@pytest.fixture(scope="module")
def heavy(tmp_path_factory):
    """The heavy launcher with slices at 60, 65, 70 s (stage 1) and 160, 200 s (stage 2), SI."""
    gen = _generator()
    times = [("a", T_A), ("m", T_M), ("b", T_B), ("s2a", 160.0), ("s2b", 200.0)]
    gen.choose_slice_times = lambda traj: times
    path = gen.build(tmp_path_factory.mktemp("heavy") / "heavy.toml", units="SI", frame=Frame())
    return load_vehicle(path)


def test_interpolated_slice_agrees_with_the_fem_solved_at_that_time(heavy):
    a, truth, b = heavy.slices[:3]
    pair = replace(heavy, slices=(a, b))
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModeTrackingWarning)
        s = slice_interpolator(pair).at(T_M)
    assert s.t == T_M
    assert sorted(s.modes.labels) == sorted(truth.modes.labels)
    rows = [truth.modes.stations.index(x) for x in s.modes.stations]
    for label in truth.modes.labels:
        i, j = s.modes.labels.index(label), truth.modes.labels.index(label)
        assert s.modes.frequencies[i] == pytest.approx(truth.modes.frequencies[j], rel=5e-3)
        got, want = s.modes.shapes[:, :, i], truth.modes.shapes[rows, :, j]
        sign = np.sign(np.sum(got * want))
        assert np.linalg.norm(got - sign * want) <= 0.025 * np.linalg.norm(want), label
    assert s.mass.mass == pytest.approx(truth.mass.mass, rel=1e-9)
    np.testing.assert_allclose(s.mass.cg, truth.mass.cg, atol=0.03)
    np.testing.assert_allclose(
        s.mass.inertia, truth.mass.inertia, rtol=0, atol=2e-3 * np.abs(truth.mass.inertia).max()
    )
    assert s.qbar == pytest.approx(truth.qbar, rel=0.02)
    assert s.aero.n_alpha == pytest.approx(truth.aero.n_alpha, rel=0.05)
    assert s.aero.x_cp == pytest.approx(truth.aero.x_cp, abs=0.5)
    assert dict(s.thrust) == pytest.approx(dict(truth.thrust), rel=1e-3)
    for got, want in zip(s.slosh, truth.slosh, strict=True):
        assert got.tank == want.tank
        assert got.frequency == pytest.approx(want.frequency, rel=0.01)
        assert got.mass == pytest.approx(want.mass, rel=1e-3)
        # the loader's relation ω² = a_x/L_p holds for the interpolated slice
        assert got.pendulum_length == pytest.approx(
            s.axial_acceleration / got.frequency**2, rel=1e-12
        )


@QUIET
def test_at_a_slice_time_the_slice_itself_comes_back(heavy):
    interp = slice_interpolator(heavy)
    s = interp.at(T_B)
    ref = heavy.slices[2]
    assert s.label == ref.label and s.qbar == ref.qbar
    np.testing.assert_allclose(np.sort(s.modes.frequencies), np.sort(ref.modes.frequencies))


@QUIET
def test_no_extrapolation_and_no_blending_across_staging(heavy):
    interp = slice_interpolator(heavy)
    assert interp.breaks == (160.0,)
    with pytest.raises(VehicleDataError, match="outside the slices"):
        interp.at(10.0)
    with pytest.raises(VehicleDataError, match="configuration change"):
        interp.at(150.0)
    assert not interp.can_interpolate(150.0) and interp.can_interpolate(180.0)
    grid = grid_slices(interp, step=20.0)
    assert [g.t for g in grid] == [60.0, 160.0, 180.0, 200.0]  # 80 … 140 s lie across staging


def test_interpolation_follows_tracks_through_a_crossing():
    """Two modes swap frequency order between slices: each blends with its own partner."""
    v = load_vehicle(QUICKSTART)
    s0, s1 = v.slices[0], v.slices[1]
    body = FEMBody(includes_slosh=False, includes_engines=False)
    stations = s0.modes.stations
    rng = np.random.default_rng(4)
    q, _ = np.linalg.qr(rng.standard_normal((6 * len(stations), 2)))
    shapes = q.reshape(len(stations), 6, 2) * 1e-3
    m0 = ModeSet(
        np.array([20.0, 30.0]), np.array([0.01, 0.02]), stations, shapes, ("low", "high"), body
    )
    # at s1 mode "low" has risen to 40 rad/s and "high" fallen to 25: listed by frequency,
    # with a flipped sign on one of them
    m1 = ModeSet(
        np.array([25.0, 40.0]),
        np.array([0.02, 0.01]),
        stations,
        np.stack([-shapes[:, :, 1], shapes[:, :, 0]], axis=2),
        ("m1", "m2"),
        body,
    )
    veh = replace(v, slices=(replace(s0, modes=m0), replace(s1, modes=m1)))
    mid = 0.5 * (s0.t + s1.t)
    s = interpolate_slice(veh, mid)
    by_label = dict(zip(s.modes.labels, s.modes.frequencies, strict=True))
    assert by_label == pytest.approx({"low": 30.0, "high": 27.5})
    k = s.modes.labels.index("high")
    np.testing.assert_allclose(s.modes.shapes[:, :, k], shapes[:, :, 1], atol=1e-15)
    assert s.modes.damping[s.modes.labels.index("low")] == pytest.approx(0.01)


def test_tracks_from_node_level_deliveries_can_be_given(heavy):
    stage1 = replace(heavy, slices=heavy.slices[:3])
    tracks = track_mode_sets([s.t for s in stage1.slices], [s.modes for s in stage1.slices])
    interp = slice_interpolator(stage1, tracks=tracks)
    assert interp.at(62.0).modes.count == 16
    with pytest.raises(VehicleDataError, match="do not match the slice times"):
        slice_interpolator(replace(heavy, slices=heavy.slices[:2]), tracks=tracks)


def test_events_are_found_from_the_slice_data():
    """q̄ sampled from a parabola with its vertex between slices: the vertex is recovered."""
    v = load_vehicle(QUICKSTART)
    t_peak, q_peak, curv = 30.0, 30_000.0, 12.0
    slices = tuple(replace(s, qbar=q_peak - curv * (s.t - t_peak) ** 2) for s in v.slices)
    ev = {e.name: e for e in flight_events(replace(v, slices=slices))}
    assert ev["max_qbar"].t == pytest.approx(t_peak, abs=1e-9)
    assert ev["max_qbar"].value == pytest.approx(q_peak, rel=1e-12)
    # Mach 1 by linear interpolation between the slices that bracket it
    machs = [s.mach for s in v.slices]
    k = next(i for i in range(len(machs) - 1) if machs[i] < 1.0 <= machs[i + 1])
    t0, t1 = v.slices[k].t, v.slices[k + 1].t
    want = t0 + (1.0 - machs[k]) / (machs[k + 1] - machs[k]) * (t1 - t0)
    assert ev["mach_1"].t == pytest.approx(want, rel=1e-12)
    # max μ_α lies next to the slice with the largest μ_α
    mu = [slice_summary(v, s).mu_alpha for s in v.slices]
    i = int(np.argmax(mu))
    lo, hi = v.slices[max(i - 1, 0)].t, v.slices[min(i + 1, len(mu) - 1)].t
    assert lo <= ev["max_mu_alpha"].t <= hi and ev["max_mu_alpha"].value >= max(mu) - 1e-12


def test_event_and_grid_slices_are_labelled_and_inside_the_span():
    v = load_vehicle(QUICKSTART)
    interp = slice_interpolator(v)
    events = event_slices(interp)
    assert {s.label for s in events} == {"max-qbar", "max-mu-alpha", "mach-1"}
    grid = grid_slices(interp, step=8.0)
    np.testing.assert_allclose([s.t for s in grid], 1.0 + 8.0 * np.arange(9))
    with pytest.raises(VehicleDataError, match="step must be a positive"):
        grid_slices(interp, step=0.0)


def test_a_mode_every_delivery_of_an_interval_names_alike_keeps_that_name_between_them():
    """The heavy launcher's liftoff→transonic pair matches poorly (liftoff's 259 rad/s mode
    continues as transonic's bend7 at 354 rad/s, liftoff's bend7 is unmatched). From transonic
    to pre-staging every delivery calls the 261 rad/s mode bend6 and the 354…398 one bend7:
    the interpolated slices there must use those names, each mode between its neighbours'
    frequencies of the same name (tracks named after the first delivery would call them
    bend6~2 and bend6)."""
    from rocketlin.vehicle.tracking import ModeTrackingWarning

    v = load_vehicle(Path(__file__).resolve().parents[2] / "vehicles" / "heavy_launcher.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModeTrackingWarning)
        interp = slice_interpolator(v)
    for t in (66.0, 77.0, 100.0, 130.0):
        k, k1 = interp.segment(t)
        a, b = v.slices[k], v.slices[k1]
        assert a.modes.labels == b.modes.labels  # both neighbours name their modes alike
        s = interp.at(t)
        assert set(s.modes.labels) == set(a.modes.labels), t
        for lab, omega in zip(s.modes.labels, s.modes.frequencies, strict=True):
            lo, hi = sorted((a.modes.frequencies[a.modes.labels.index(lab)],
                             b.modes.frequencies[b.modes.labels.index(lab)]))  # fmt: skip
            assert lo * (1 - 1e-12) <= omega <= hi * (1 + 1e-12), (t, lab)
        assert interp.at(a.t).modes.labels == a.modes.labels  # the delivery itself, too
