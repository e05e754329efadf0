"""Charts: each plot function draws on the given axes, returns its artists, and puts markers where
the analysis says the crossings and critical points are (invariants, not pixel checks)."""

from __future__ import annotations

import subprocess
import sys
import tomllib

import numpy as np
import pytest

from rocketlin.plot import (
    bode_plot,
    compress_radius,
    exclusion_zone,
    frequency_response,
    gain_schedule_plot,
    margin_history_plot,
    nichols_plot,
    nyquist_plot,
    pole_map_plot,
)
from rocketlin.plot._mpl import new_figure

from .conftest import ROOT


def _crit_distance(phase_deg):
    """Distance (deg) of a phase from the nearest critical phase −180° + k·360°."""
    return np.abs((np.asarray(phase_deg) + 180.0 + 180.0) % 360.0 - 180.0)


@pytest.fixture(scope="module")
def response(liftoff_pitch):
    _, _, loop, sm, modes = liftoff_pitch
    return frequency_response(
        loop, modes=modes, extra=[c.frequency for c in sm.report.crossings.all]
    )


def test_frequency_response_matches_a_dense_solve_with_the_delay(liftoff_pitch, response):
    _, _, loop, _, _ = liftoff_pitch
    sys_ = loop.system
    w = response.omega[:: max(1, response.omega.size // 40)]
    n = sys_.A.shape[0]
    dense = np.array([(sys_.C @ np.linalg.solve(1j * x * np.eye(n) - sys_.A, sys_.B) + sys_.D)[0, 0]
                      for x in w]) * np.exp(-1j * w * loop.delay)  # fmt: skip
    got = response.values[:: max(1, response.omega.size // 40)]
    assert np.allclose(got, dense, rtol=1e-8, atol=1e-12)
    # and the loop layer's own exact evaluation (frequency elements) agrees
    assert np.allclose(got, loop.open_loop.response(w)[:, 0, 0], rtol=1e-8, atol=1e-12)
    assert response.label == "liftoff pitch"
    assert {m.name for m in response.modes} == {"bend1.pitch", "bend2.pitch", "slosh.prop"}
    for m in response.modes:  # mode frequencies are grid points, so markers sit on the curve
        assert np.min(np.abs(response.omega - m.frequency)) <= 1e-12 * m.frequency


def test_bode_marks_crossings_on_the_0db_and_critical_phase_lines(liftoff_pitch, response):
    sm = liftoff_pitch[3]
    fig = new_figure()
    ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    art = bode_plot(response, sm.report, ax=(ax_m, ax_p))
    assert (
        art["axes"] == (ax_m, ax_p) and art["magnitude"].axes is ax_m and art["phase"].axes is ax_p
    )
    shown = [
        c for c in sm.report.crossings.all if response.omega[0] <= c.frequency <= response.omega[-1]
    ]
    assert len(art["crossings"]) == len(shown) > 0
    for c, mk in zip(shown, art["crossings"], strict=True):
        x, y = mk.get_xdata()[0], mk.get_ydata()[0]
        assert x == pytest.approx(c.frequency)
        if c.kind == "gain":
            assert mk.axes is ax_m and abs(y) < 1e-6
        else:
            assert mk.axes is ax_p and _crit_distance(y) < 1e-6
    # a vertical line for each mode on both axes, plus a label
    assert len(art["modes"]) == 3 * len(response.modes)


def test_nichols_critical_points_zones_and_markers(quickstart, liftoff_pitch, response):
    sm = liftoff_pitch[3]
    crit = quickstart.criteria
    fig = new_figure()
    ax = fig.add_subplot()
    art = nichols_plot(response, sm.report, ax=ax, criteria=crit)
    lo, hi = ax.get_xlim()
    assert hi - lo == pytest.approx(720.0) and lo == pytest.approx(art["offset"])
    xs = sorted(m.get_xdata()[0] for m in art["critical"])
    expected = [c for c in -180.0 + 360.0 * np.arange(-4, 4) if lo <= c <= hi]
    assert xs == pytest.approx(expected) and all(m.get_ydata()[0] == 0.0 for m in art["critical"])
    assert len(art["zones"]) == len(expected)
    zone = exclusion_zone(crit, centre_deg=-180.0)
    assert (
        zone[:, 1].max() == crit.aero_gain_margin_db
        and zone[:, 1].min() == -crit.rigid_gain_margin_db
    )
    assert np.ptp(zone[:, 0]) == pytest.approx(2 * crit.phase_margin_deg)
    for c, mk in zip(
        [c for c in sm.report.crossings.all if c.magnitude_db >= -50], art["crossings"], strict=True
    ):
        x, y = mk.get_xdata()[0], mk.get_ydata()[0]
        assert lo - 1e-9 <= x <= hi + 1e-9
        if c.kind == "gain":
            assert abs(y) < 1e-6
        else:
            assert _crit_distance(x) < 1e-6 and y == pytest.approx(c.magnitude_db, abs=1e-6)


def test_nichols_overlays_several_responses_with_one_window(quickstart):
    from rocketlin.analysis.vehicle import loop_modes
    from rocketlin.loops import tvc_loop

    resps = [frequency_response(tvc_loop(quickstart, s, axis="pitch"), modes=loop_modes(s, "pitch"))
             for s in quickstart.slices]  # fmt: skip
    art = nichols_plot(resps, criteria=quickstart.criteria)
    assert len(art["curves"]) == 3
    assert {c.get_label() for c in art["curves"]} == {f"{s.name} pitch" for s in quickstart.slices}
    assert art["legend"] is not None
    with pytest.raises(ValueError, match="one each"):
        nichols_plot(resps, [None])


def test_nyquist_compression_and_markers(liftoff_pitch, response):
    z = np.array([0.5, -2.0 + 0j, 3.0j, 30.0 * np.exp(0.7j), 1e12])
    c = compress_radius(z, 3.0)
    assert np.allclose(c[:3], z[:3])  # inside R untouched
    assert np.allclose(np.angle(c[3:]), np.angle(z[3:]))  # angle kept
    assert abs(c[3]) == pytest.approx(3.0 * (2 - 3.0 / 30.0)) and abs(c[4]) < 6.0
    sm = liftoff_pitch[3]
    art = nyquist_plot(response, sm.report)
    assert art["critical"].get_xdata()[0] == -1.0
    for cr, mk in zip(
        [c for c in sm.report.crossings.all if c.frequency > 0], art["crossings"], strict=True
    ):
        v = complex(mk.get_xdata()[0], mk.get_ydata()[0])
        if cr.kind == "gain":
            assert abs(v) == pytest.approx(1.0, abs=1e-6)
        else:
            assert abs(v.imag) < 1e-6 and v.real < 0


def test_pole_map_marks_unstable_poles():
    poles = np.array([-1 + 2j, -1 - 2j, 0.5 + 1j, 0.5 - 1j, -3.0])
    art = pole_map_plot(poles)
    assert len(art["unstable"].get_xdata()) == 1
    assert sorted(art["stable"].get_ydata()) == pytest.approx([1 / np.sqrt(5), 1.0])
    assert art["unstable"].get_ydata()[0] == pytest.approx(-0.5 / np.sqrt(1.25))


def test_margin_history_follows_the_results(quickstart):
    from rocketlin.analysis.vehicle import vehicle_margins

    res = vehicle_margins(quickstart)
    art = margin_history_plot(res, "rigid_phase_margin", criteria=quickstart.criteria)
    assert [ln.get_label() for ln in art["lines"]] == ["pitch", "yaw"]
    pitch = [r for r in res if r.axis == "pitch"]
    assert list(art["lines"][0].get_xdata()) == [r.t for r in pitch]
    assert np.allclose(
        art["lines"][0].get_ydata(), [r.report.classified.rigid_phase_margin_deg for r in pitch]
    )
    assert art["requirement"].get_ydata()[0] == quickstart.criteria.phase_margin_deg
    n_failed = sum(
        not next(v for v in r.report.verdicts if v.name == "rigid_phase_margin").passed for r in res
    )
    assert sum(len(m.get_xdata()) for m in art["failed"]) == n_failed
    n_unstable = sum(not r.report.stable for r in res)
    assert sum(len(m.get_xdata()) for m in art["unstable"]) == n_unstable
    delay = margin_history_plot(res, "delay_margin")
    assert (
        delay["requirement"].get_ydata()[0] == 1000.0 * quickstart.criteria.delay_margin_s
    )  # in ms


def test_gain_schedule_breakpoints_are_the_file_values(quickstart):
    doc = tomllib.loads((ROOT / "vehicles" / "quickstart.toml").read_text())
    sched = doc["controller"]["schedule"]
    art = gain_schedule_plot(
        quickstart.controller, axis="pitch", gain="kd", slice_times=quickstart.times
    )
    assert list(art["breakpoints"].get_xdata()) == sched["times"]
    assert np.allclose(art["breakpoints"].get_ydata(), sched["pitch"]["kd"])
    assert art["line"].get_xdata()[0] == sched["times"][0]


def test_plot_package_does_not_import_matplotlib_until_drawing():
    code = ("import sys, rocketlin.plot, rocketlin.report, rocketlin.cli;"
            " rocketlin.cli.build_parser(); print('matplotlib' in sys.modules)")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_no_pyplot_figures_are_created(response):
    before = None
    if "matplotlib.pyplot" in sys.modules:
        before = sys.modules["matplotlib.pyplot"].get_fignums()
    art = bode_plot(response)
    assert art["axes"][0].figure.canvas.__class__.__name__ == "FigureCanvasAgg"
    if before is not None:
        assert sys.modules["matplotlib.pyplot"].get_fignums() == before


def test_s_plane_zeros_match_python_control(liftoff_pitch):
    """The s-plane map's open-loop zeros against python-control's (an independent computation)."""
    import control

    from rocketlin.plot.nyquist import s_plane_plot, transmission_zeros

    loop = liftoff_pitch[2]
    s = loop.system
    ours = np.sort_complex(transmission_zeros(s))
    ref = np.sort_complex(control.zeros(control.ss(s.A, s.B, s.C, s.D)))
    assert ours.size == ref.size and np.allclose(ours, ref, rtol=1e-6, atol=1e-8)
    out = s_plane_plot(s.poles(), ours, liftoff_pitch[3].report.certificate.closed_loop_poles)
    assert len(out["zeros"].get_xdata()) == ours.size


def test_bode_shows_margin_values(liftoff_pitch):
    from rocketlin.plot import bode_plot
    from rocketlin.plot.response import frequency_response

    _, _, loop, sm, modes = liftoff_pitch
    out = bode_plot(frequency_response(loop, modes=modes), sm.report)
    texts = [t.get_text() for t in out["margins"] if hasattr(t, "get_text")]
    cls = sm.report.classified
    assert any(t.startswith(f"GM {cls.rigid_gain_margin_db:.1f} dB") for t in texts)
    assert any(t.startswith(f"PM {cls.rigid_phase_margin_deg:.1f}°") for t in texts)


def _tank_loop(ws, ka):
    """Rigid pitch + actuator + tanks at one data frequency ω_s (couplings k·a), PD law, LinearSystem.

    Undamped, one tank: (s² − μ_α)(s² + ω_s²) = k·a places the coupled (loaded) slosh resonance
    away from ω_s; a second tank of the same ω_s adds an uncoupled pair exactly at ω_s."""
    from rocketlin.linsys import LinearSystem

    mu_a, mu_c, kp, kd, wa = 1.2, 3.5, 3.0, 0.9, 60.0
    names = ["act.delta", "act.rate", "rigid.theta", "rigid.q"]
    for i in range(len(ka)):
        names += [f"slosh.t{i + 1}.x", f"slosh.t{i + 1}.x.dot"]
    n = len(names)
    A, B, C = np.zeros((n, n)), np.zeros((n, 1)), np.zeros((1, n))
    A[0, 1], A[1, 0], A[1, 1], B[1, 0] = 1.0, -(wa**2), -2 * 0.7 * wa, wa**2
    A[2, 3], A[3, 2], A[3, 0] = 1.0, mu_a, mu_c
    for i, c in enumerate(ka):
        x, v = 4 + 2 * i, 5 + 2 * i
        A[x, v], A[v, x], A[v, v], A[v, 2], A[3, x] = 1.0, -(ws**2), -2 * 0.005 * ws, c, 1.0
    C[0, 2], C[0, 3] = kp, kd
    return LinearSystem(A, B, C, np.zeros((1, 1)), tuple(names), ("u",), ("y",), name="tanks")


def test_modes_are_marked_at_their_loaded_resonance_not_the_data_frequency():
    """Two tanks at ω_s = 4.5 rad/s, the coupled pair 12 % above it: t1 owns the lobe and is
    marked at the dense local maximum of |L| (not at 4.5); t2 has no peak of its own and is
    marked at its own (uncoupled) pole pair, from the classification."""
    from rocketlin.analysis import LoopMode, LoopModes, stability_margins

    ws, big, mu_a = 4.5, 1.12 * 4.5, 1.2
    ka = (mu_a + big**2) * (big**2 - ws**2)
    sys_ = _tank_loop(ws, (0.7 * ka, 0.3 * ka))
    modes = LoopModes(tuple(LoopMode(f"slosh.t{i}", "slosh", ws, 0.005) for i in (1, 2)))
    rep = stability_margins(sys_, modes=modes)
    t1, t2 = rep.classified.modes
    assert t1.stabilisation != "none" and t2.stabilisation == "none"
    extra = [c.frequency for c in rep.crossings.all] + [t1.peak_frequency, t2.loaded_frequency]
    resp = frequency_response(sys_, modes=modes, extra=extra)
    fig = new_figure()
    art = bode_plot(resp, rep, ax=fig.subplots(2, 1, sharex=True))
    lines = [a for a in art["modes"] if hasattr(a, "get_xdata")]
    xs = sorted({float(a.get_xdata()[0]) for a in lines})
    # dense brute force: the local maximum of |L| near the coupled pair
    n = sys_.A.shape[0]
    w = np.linspace(0.9 * big, 1.1 * big, 20001)
    mag = np.abs([(sys_.C @ np.linalg.solve(1j * x * np.eye(n) - sys_.A, sys_.B))[0, 0] for x in w])
    k = int(np.argmax(mag))
    assert 0 < k < w.size - 1
    assert xs[1] == pytest.approx(w[k], abs=2 * (w[1] - w[0]))  # t1 at the loaded peak
    assert xs[1] == t1.peak_frequency and abs(xs[1] / ws - 1) > 0.1
    assert xs[0] == pytest.approx(t2.loaded_frequency) and xs[0] == pytest.approx(ws, rel=1e-6)
    art = nichols_plot(resp, rep)
    marks = {round(float(m.get_ydata()[0]), 9) for m in art["modes"]}
    j = int(np.argmin(np.abs(resp.omega - t1.peak_frequency)))
    assert resp.omega[j] == t1.peak_frequency  # a grid point: the marker sits on the peak
    assert round(float(resp.magnitude_db[j]), 9) in marks
