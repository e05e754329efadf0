"""Tests of the mode-file formats (stations TOML, nodes .npz, NASTRAN punch) and their conversion.

Expected numbers come from the unit definitions (1 in = 0.0254 m, 1 lbf = 4.4482216152605 N,
NIST SP 811), from hand-written files, and from an independent beam FEM solved once in SI and
once in inches/slinches (mass-normalised eigenvectors must agree after conversion).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from rocketlin.errors import ModeDataError
from rocketlin.frames import Frame
from rocketlin.units import unit_system
from rocketlin.vehicle.modefiles import (
    MODE_FORMATS,
    RawModeData,
    read_mode_file,
    read_node_modes,
    read_punch_modes,
    read_station_modes,
    to_mode_set,
    write_node_modes,
    write_punch_modes,
    write_station_modes,
)
from rocketlin.vehicle.model import FEMBody, ModeSet

DATA = Path(__file__).resolve().parents[1] / "data" / "modes"

IN = 0.0254  # m, exact
LBF = 4.4482216152605  # N, exact
SLINCH = LBF / IN  # kg = 175.126835...
SI = unit_system("SI")
INCH = unit_system("in-slinch-s")
BODY = FEMBody(includes_slosh=False, includes_engines=False)
FRAMES = [Frame(), Frame("aft", "z"), Frame("aft", "y")]
FRAME_IDS = ["x-fwd", "x-aft-flip-z", "x-aft-flip-y"]
UNITS = [SI, INCH]


def _convert(raw, units, frame, **kw):
    kw.setdefault("body", BODY)
    kw.setdefault("source_key", "test.toml: slices[0].modes")
    return to_mode_set(raw, units=units, frame=frame, **kw)


def _random_modes(seed=0, n_stations=4, n_modes=3) -> ModeSet:
    rng = np.random.default_rng(seed)
    return ModeSet(
        frequencies=np.sort(rng.uniform(5.0, 80.0, n_modes)),
        damping=rng.uniform(0.001, 0.05, n_modes),
        stations=tuple(f"st{k}" for k in range(n_stations - 1)) + ("gyro.aft",),
        shapes=rng.normal(scale=1e-2, size=(n_stations, 6, n_modes)),
        labels=tuple(f"bend{k + 1}" for k in range(n_modes)),
        body=BODY,
        source="",
    )


def _random_nodes(seed=1, n_nodes=5, n_modes=3):
    rng = np.random.default_rng(seed)
    ids = np.array([7, 101, 3, 2000, 55][:n_nodes])
    vec = rng.normal(scale=1e-2, size=(n_modes, n_nodes, 6))
    omega = np.sort(rng.uniform(5.0, 80.0, n_modes))
    return ids, vec, omega


# ----------------------------------------------------------------------------- unit invariants


def test_slinch_is_175_1268_kg():
    assert SLINCH == pytest.approx(175.1268, rel=1e-6)
    assert INCH.mass_kg == pytest.approx(SLINCH, rel=1e-15)
    assert INCH.length_m == IN


def _one_point_file(tmp_path, mgen, values, name="one.toml"):
    dofs = ("tx", "ty", "tz", "rx", "ry", "rz")
    body = "\n".join(f"{d} = [{v!r}]" for d, v in zip(dofs, values, strict=True))
    text = f"[modes]\nfrequency_hz = [3.0]\ngeneralised_mass = [{mgen!r}]\n[stations.p]\n{body}\n"
    path = tmp_path / name
    path.write_text(text)
    return path


def test_mass_normalised_inch_slinch_conversion_hand_numbers(tmp_path):
    """m_gen = 1 slinch: φ_t[1/√kg] = φ_t/√175.1268…, σ[rad/(m√kg)] = σ/(0.0254·√175.1268…)."""
    path = _one_point_file(tmp_path, 1.0, [1.0, 2.0, -3.0, 0.5, 0.25, -1.0])
    modes = _convert(read_station_modes(path), INCH, Frame())
    phi = modes.shape("p")[:, 0]
    root = math.sqrt(175.126835246)  # by hand from 4.4482216152605/0.0254
    np.testing.assert_allclose(phi[:3], np.array([1.0, 2.0, -3.0]) / root, rtol=1e-10)
    np.testing.assert_allclose(phi[3:], np.array([0.5, 0.25, -1.0]) / (0.0254 * root), rtol=1e-10)
    assert phi[0] == pytest.approx(0.0755655, rel=1e-6)  # 1/13.233549
    assert phi[3] == pytest.approx(0.5 * 2.975020, rel=1e-6)  # 1/(0.0254·13.233549) = 2.975020
    np.testing.assert_allclose(modes.frequencies, [2 * math.pi * 3.0], rtol=1e-15)


def _beam_matrices(x, ei, mu):
    """Euler–Bernoulli beam, cubic Hermite elements; DOFs (w, dw/dx) per node, x ascending."""
    n = len(x)
    k_glob = np.zeros((2 * n, 2 * n))
    m_glob = np.zeros((2 * n, 2 * n))
    for e in range(n - 1):
        h = x[e + 1] - x[e]
        k = ei[e] / h**3 * np.array(
            [[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
             [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]
        )  # fmt: skip
        m = mu[e] * h / 420 * np.array(
            [[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
             [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]]
        )  # fmt: skip
        s = slice(2 * e, 2 * e + 4)
        k_glob[s, s] += k
        m_glob[s, s] += m
    return k_glob, m_glob


@pytest.mark.parametrize("frame", FRAMES[1:], ids=FRAME_IDS[1:])
def test_converted_fem_modes_equal_modes_of_the_same_beam_solved_in_si(tmp_path, frame):
    """A non-uniform free-free beam solved in SI (body frame) and in in/slinch (FEM frame, x aft).

    The mass-normalised eigenvectors of the inch model, written as a nodes file and converted,
    must equal those of the SI model (up to the sign of each mode): this is the check that the
    conversion keeps Φᵀ M Φ = I. Bending in the x–z plane: ry = −dw/dx in every proper frame.
    """
    ell, n_el = 30.0, 8
    x_body = np.linspace(-ell, 0.0, n_el + 1)  # m, body x forward, nose at 0
    mid_body = 0.5 * (x_body[1:] + x_body[:-1])
    ei_si = 2.0e9 * (1.0 + 0.4 * mid_body / ell)  # N·m²
    mu_si = 800.0 * (1.0 - 0.5 * mid_body / ell)  # kg/m
    k_si, m_si = _beam_matrices(x_body, ei_si, mu_si)
    w2_si, v_si = scipy.linalg.eigh(k_si, m_si)

    x_file = np.sort(-x_body) / IN  # in, file x aft: node j of the file is body node n_el − j
    mid_file_body = -0.5 * (x_file[1:] + x_file[:-1]) * IN
    ei_in = 2.0e9 * (1.0 + 0.4 * mid_file_body / ell) / (LBF * IN**2)  # lbf·in²
    mu_in = 800.0 * (1.0 - 0.5 * mid_file_body / ell) * IN / SLINCH  # slinch/in
    k_in, m_in = _beam_matrices(x_file, ei_in, mu_in)
    w2_in, v_in = scipy.linalg.eigh(k_in, m_in)

    elastic = slice(2, 6)  # two rigid-body modes first
    np.testing.assert_allclose(w2_in[elastic], w2_si[elastic], rtol=1e-9)
    n_modes = 4
    vec = np.zeros((n_modes, n_el + 1, 6))
    vec[:, :, 2] = v_in[0::2, elastic].T  # tz = w
    vec[:, :, 4] = -v_in[1::2, elastic].T  # ry = −dw/dx
    ids = np.arange(101, 101 + n_el + 1)
    path = tmp_path / "beam.npz"
    with open(path, "wb") as f:
        np.savez(
            f,
            node_ids=ids,
            eigenvectors=vec,
            frequency_hz=np.sqrt(w2_in[elastic]) / (2 * math.pi),
            generalised_mass=np.ones(n_modes),
        )
    stations = {f"s{k}": int(ids[n_el - k]) for k in range(n_el + 1)}
    modes = _convert(read_node_modes(path), INCH, frame, station_points=stations)

    expected = np.zeros((n_el + 1, 6, n_modes))
    expected[:, 2, :] = v_si[0::2, elastic]
    expected[:, 4, :] = -v_si[1::2, elastic]
    signs = np.sign(np.einsum("sdm,sdm->m", modes.shapes, expected))
    np.testing.assert_allclose(
        modes.shapes * signs, expected, rtol=1e-7, atol=1e-9 * np.abs(expected).max()
    )
    np.testing.assert_allclose(modes.frequencies, np.sqrt(w2_si[elastic]), rtol=1e-9)
    # Φᵀ M Φ = I with the SI mass matrix, from the converted shapes alone
    phi = np.zeros((2 * (n_el + 1), n_modes))
    phi[0::2] = modes.shapes[:, 2, :]
    phi[1::2] = -modes.shapes[:, 4, :]
    np.testing.assert_allclose(phi.T @ m_si @ phi, np.eye(n_modes), atol=1e-9)


@pytest.mark.parametrize(
    ("frame", "signs"),
    [
        (Frame(), [1, 1, 1, 1, 1, 1]),
        (Frame("aft", "z"), [-1, 1, -1, -1, 1, -1]),
        (Frame("aft", "y"), [-1, -1, 1, -1, -1, 1]),
    ],
    ids=FRAME_IDS,
)
def test_frame_rotation_hand_numbers(tmp_path, frame, signs):
    values = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    path = _one_point_file(tmp_path, 1.0, values)
    modes = _convert(read_station_modes(path), SI, frame)
    np.testing.assert_array_equal(modes.shape("p")[:, 0], np.array(values) * signs)


def test_hand_written_station_file_in_inches(tmp_path):
    raw = read_station_modes(DATA / "two_station_inch.toml")
    assert raw.points == ("gimbal", "gyro.aft")
    assert raw.labels == ("bend1", "bend2")
    np.testing.assert_allclose(raw.frequencies, 2 * math.pi * np.array([2.0, 5.5]), rtol=1e-15)
    modes = _convert(
        raw,
        INCH,
        Frame("aft", "z"),
        station_points={"gyro": "gyro.aft", "gimbal": "gimbal"},
        renormalise=True,
    )
    assert modes.stations == ("gyro", "gimbal")
    assert modes.labels == ("bend1", "bend2")
    np.testing.assert_array_equal(modes.damping, [0.01, 0.02])
    sq = np.sqrt(SLINCH * np.array([1.0, 4.0]))  # √(κ m)
    gimbal, gyro = modes.shape("gimbal"), modes.shape("gyro")
    # x aft, z flipped: tz → −tz, ry → ry, tx → −tx, ty → ty, rz → −rz
    np.testing.assert_allclose(gimbal[2], -np.array([1.0, -2.0]) / sq, rtol=1e-12)
    np.testing.assert_allclose(gimbal[4], np.array([0.01, 0.03]) / (IN * sq), rtol=1e-12)
    np.testing.assert_allclose(gyro[0], -np.array([0.0, 0.5]) / sq, rtol=1e-12)
    np.testing.assert_allclose(gyro[1], np.array([0.25, 0.0]) / sq, rtol=1e-12)
    np.testing.assert_allclose(gyro[5], np.array([0.02, 0.0]) / (IN * sq), rtol=1e-12)
    assert not gimbal[[0, 1, 3, 5]].any() and not gyro[[2, 3, 4]].any()


# --------------------------------------------------------------------------- renormalisation


def test_renormalisation_scales_by_root_generalised_mass(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(
        "[modes]\nomega = [10.0, 20.0]\ngeneralised_mass = [4.0, 0.25]\n"
        "[stations.a]\ntx = [2.0, 3.0]\nrz = [1.0, 1.0]\n"
    )
    raw = read_station_modes(path)
    np.testing.assert_array_equal(raw.frequencies, [10.0, 20.0])
    modes = _convert(raw, INCH, Frame(), renormalise=True)
    m = np.array([4.0, 0.25]) * SLINCH
    np.testing.assert_allclose(modes.shape("a")[0], np.array([2.0, 3.0]) / np.sqrt(m), rtol=1e-12)
    np.testing.assert_allclose(modes.shape("a")[5], 1.0 / (IN * np.sqrt(m)), rtol=1e-12)

    with pytest.raises(ModeDataError) as info:
        _convert(raw, INCH, Frame(), renormalise=False)
    msg = str(info.value)
    assert "renormalise = true" in msg and "mode 1 = 4" in msg and "mode 2 = 0.25" in msg
    assert str(path) in msg and "slinch" in msg and "test.toml: slices[0].modes" in msg


@pytest.mark.parametrize(("mgen", "ok"), [(1.0 + 1e-12, True), (1.0 - 1e-6, False)])
def test_unit_generalised_mass_tolerance(tmp_path, mgen, ok):
    raw = read_station_modes(_one_point_file(tmp_path, mgen, [1.0] * 6))
    if ok:
        _convert(raw, SI, Frame())
    else:
        with pytest.raises(ModeDataError, match="renormalise = true"):
            _convert(raw, SI, Frame())


def test_generalised_mass_override_and_missing(tmp_path):
    ids, vec, omega = _random_nodes()
    path = tmp_path / "m.pch"
    write_punch_modes(
        path, node_ids=ids, eigenvectors=vec, frequencies=omega, units=SI, frame=Frame()
    )
    raw = read_punch_modes(path)
    assert raw.generalised_mass is None and raw.damping is None and raw.labels is None
    with pytest.raises(ModeDataError, match="never assumed") as info:
        _convert(raw, SI, Frame())
    assert "generalised_mass" in str(info.value) and str(path) in str(info.value)
    modes = _convert(raw, SI, Frame(), generalised_mass=[1.0, 4.0, 1.0], renormalise=True)
    expected = np.transpose(vec, (1, 2, 0)) / np.sqrt([1.0, 4.0, 1.0])
    np.testing.assert_allclose(modes.shapes, expected, rtol=1e-6, atol=1e-9)
    # an override replaces the file's value
    station = read_station_modes(_one_point_file(tmp_path, 1.0, [1.0] * 6))
    halved = _convert(station, SI, Frame(), generalised_mass=4.0, renormalise=True)
    np.testing.assert_allclose(halved.shapes, 0.5, rtol=1e-15)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"generalised_mass": -1.0, "renormalise": True}, "finite and > 0"),
        ({"generalised_mass": [1.0, 1.0]}, r"shape \(1,\)"),
        ({"generalised_mass": "one"}, "expected a number"),
        ({"damping": 1.0}, r"\[0, 1\)"),
        ({"damping": -0.1}, r"\[0, 1\)"),
        ({"default_damping": float("nan")}, r"\[0, 1\)"),
        ({"labels": ["a", "b"]}, "labels"),
        ({"station_points": {}}, "non-empty mapping"),
        ({"station_points": {"gimbal": "nowhere"}}, "'gimbal' maps to station 'nowhere'"),
    ],
)
def test_conversion_rejects_bad_options(tmp_path, kw, match):
    raw = read_station_modes(_one_point_file(tmp_path, 1.0, [1.0] * 6))
    with pytest.raises(ModeDataError, match=match):
        _convert(raw, SI, Frame(), **kw)


# building blocks of small station files: [modes] lines, then a station table
OMEGA = "omega = [1.0]\n"
MASS = "generalised_mass = 1.0\n"
TX = "[stations.a]\ntx = [1.0]\n"


def _toml(*modes_lines: str, stations: str = TX, top: str = "") -> str:
    return top + "[modes]\n" + "".join(modes_lines) + stations


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (_toml("frequency_hz = [0.0]\n", MASS), "> 0 rad/s"),
        (_toml("frequency_hz = [nan]\n", MASS), "mode 1 = nan"),
        (_toml(OMEGA, "generalised_mass = 0.0\n"), "finite and > 0"),
        (_toml(OMEGA, MASS, "damping = 1.0\n"), r"\[0, 1\)"),
        (_toml(OMEGA, MASS, stations="[stations.p]\nry = [inf]\n"), "DOF ry, mode 1"),
    ],
)
def test_conversion_rejects_bad_file_values(tmp_path, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ModeDataError, match=match) as info:
        _convert(read_station_modes(path), SI, Frame())
    assert str(path) in str(info.value)


def test_defaults_and_overrides(tmp_path):
    ids, vec, omega = _random_nodes(n_modes=2)
    path = tmp_path / "n.npz"
    write_node_modes(
        path, node_ids=ids, eigenvectors=vec, frequencies=omega, units=SI, frame=Frame()
    )
    raw = read_node_modes(path)
    modes = _convert(raw, SI, Frame(), default_damping=0.007)
    assert modes.labels == ("mode1", "mode2")
    np.testing.assert_array_equal(modes.damping, [0.007, 0.007])
    assert modes.stations == tuple(str(i) for i in ids)  # no station map: every node
    assert modes.source == str(path) and modes.body == BODY
    modes = _convert(raw, SI, Frame(), damping=[0.01, 0.02], labels=["a", "b"])
    np.testing.assert_array_equal(modes.damping, [0.01, 0.02])
    assert modes.labels == ("a", "b")


def test_options_are_keyword_only(tmp_path):
    raw = read_station_modes(_one_point_file(tmp_path, 1.0, [1.0] * 6))
    with pytest.raises(TypeError):
        to_mode_set(raw, SI, Frame(), BODY)  # type: ignore[misc]
    with pytest.raises(TypeError):
        to_mode_set(raw, units=SI, frame=Frame(), body=BODY, renormalize=True)  # type: ignore[call-arg]


# ------------------------------------------------------------------------------- round trips


@pytest.mark.parametrize("frame", FRAMES, ids=FRAME_IDS)
@pytest.mark.parametrize("units", UNITS, ids=lambda u: u.name)
@pytest.mark.parametrize("key", ["frequency_hz", "omega"])
def test_station_round_trip(tmp_path, units, frame, key):
    modes = _random_modes()
    path = write_station_modes(
        tmp_path / "s.toml", modes, units=units, frame=frame, frequency_key=key
    )
    raw = read_mode_file(path, "stations")
    assert raw.points == modes.stations
    back = _convert(raw, units, frame, station_points={s: s for s in modes.stations})
    np.testing.assert_allclose(back.frequencies, modes.frequencies, rtol=1e-15)
    np.testing.assert_allclose(back.shapes, modes.shapes, rtol=1e-14, atol=0)
    np.testing.assert_array_equal(back.damping, modes.damping)
    assert back.labels == modes.labels and back.stations == modes.stations


@pytest.mark.parametrize("units", UNITS, ids=lambda u: u.name)
def test_station_round_trip_with_non_unit_generalised_mass(tmp_path, units):
    modes = _random_modes(n_modes=3)
    mgen = [2.0, 0.5, 30.0]
    path = write_station_modes(
        tmp_path / "s.toml", modes, units=units, frame=Frame("aft", "z"), generalised_mass=mgen
    )
    raw = read_station_modes(path)
    np.testing.assert_array_equal(raw.generalised_mass, mgen)
    back = _convert(raw, units, Frame("aft", "z"), renormalise=True)
    np.testing.assert_allclose(back.shapes, modes.shapes, rtol=1e-14)
    with pytest.raises(ModeDataError, match="renormalise"):
        _convert(raw, units, Frame("aft", "z"))


def test_station_writer_leaves_out_zero_dofs(tmp_path):
    modes = _random_modes()
    planar = np.array(modes.shapes)
    planar[:, [0, 1, 3, 5], :] = 0.0
    planar[0] = 0.0
    modes = ModeSet(modes.frequencies, modes.damping, modes.stations, planar, modes.labels, BODY)
    path = write_station_modes(tmp_path / "p.toml", modes, units=INCH, frame=Frame("aft", "y"))
    text = path.read_text()
    assert "rz =" not in text and "tx =" in text  # station 0 is all zero: one key written
    back = _convert(read_station_modes(path), INCH, Frame("aft", "y"))
    np.testing.assert_allclose(back.shapes, planar, rtol=1e-14)


@pytest.mark.parametrize("frame", FRAMES, ids=FRAME_IDS)
@pytest.mark.parametrize("units", UNITS, ids=lambda u: u.name)
def test_nodes_round_trip(tmp_path, units, frame):
    ids, vec, omega = _random_nodes()
    path = tmp_path / "modes.dat"  # written exactly at the path given (no .npz appended)
    write_node_modes(
        path,
        node_ids=ids,
        eigenvectors=vec,
        frequencies=omega,
        units=units,
        frame=frame,
        damping=[0.01, 0.02, 0.03],
        labels=["b1", "b2", "b3"],
    )
    raw = read_mode_file(path, "nodes")
    assert raw.points == tuple(int(i) for i in ids)
    back = _convert(raw, units, frame, station_points={"nose": 2000, "tail": 7})
    assert back.stations == ("nose", "tail") and back.labels == ("b1", "b2", "b3")
    np.testing.assert_allclose(back.frequencies, omega, rtol=1e-15)
    np.testing.assert_allclose(back.damping, [0.01, 0.02, 0.03])
    np.testing.assert_allclose(back.shapes, np.transpose(vec[:, [3, 0], :], (1, 2, 0)), rtol=1e-14)


@pytest.mark.parametrize("frame", FRAMES, ids=FRAME_IDS)
@pytest.mark.parametrize("units", UNITS, ids=lambda u: u.name)
@pytest.mark.parametrize(("digits", "rtol"), [(6, 6e-7), (10, 6e-11)])
def test_punch_round_trip(tmp_path, units, frame, digits, rtol):
    ids, vec, omega = _random_nodes()
    path = tmp_path / "modes.pch"
    write_punch_modes(
        path,
        node_ids=ids,
        eigenvectors=vec,
        frequencies=omega,
        units=units,
        frame=frame,
        mode_ids=[7, 8, 9],
        title="round trip",
        digits=digits,
    )
    lines = path.read_text().splitlines()
    assert all(len(line) == 80 for line in lines)
    assert [int(line[72:]) for line in lines] == list(range(1, len(lines) + 1))
    raw = read_mode_file(path, "punch")
    assert raw.mode_ids == (7, 8, 9) and raw.points == tuple(int(i) for i in ids)
    back = _convert(raw, units, frame, station_points={"a": 55, "b": 101}, generalised_mass=1.0)
    assert back.labels == ("mode7", "mode8", "mode9")
    np.testing.assert_allclose(back.frequencies, omega, rtol=rtol)
    expected = np.transpose(vec[:, [4, 1], :], (1, 2, 0))
    np.testing.assert_allclose(back.shapes, expected, rtol=rtol)


def test_punch_writer_layout_columns(tmp_path):
    path = tmp_path / "c.pch"
    vec = np.zeros((1, 1, 6))
    vec[0, 0] = [1.0, -2.0, 3e-120, 4.0, 5.0, -6.0]  # 3e-120 cannot fit two exponent digits
    write_punch_modes(
        path,
        node_ids=[12345],
        eigenvectors=vec,
        frequencies=[2 * math.pi * 10],
        units=SI,
        frame=Frame(),
    )
    lines = path.read_text().splitlines()
    assert lines[3].startswith("$EIGENVECTOR") and lines[4].startswith("$REAL OUTPUT")
    assert lines[5][:25] == "$SUBCASE ID =           1"
    assert lines[6][:42] == "$EIGENVALUE =  3.9478418E+03  MODE =     1"
    assert (
        lines[7][:72] == "     12345       G      1.000000E+00     -2.000000E+00      0.000000E+00"
    )
    assert (
        lines[8][:72] == "-CONT-                  4.000000E+00      5.000000E+00     -6.000000E+00"
    )


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"digits": 11}, "digits"),
        ({"frequencies": [0.0]}, "> 0 rad/s"),
        ({"node_ids": [0]}, "grid ids"),
        ({"node_ids": [1.5]}, "distinct integers"),
        ({"mode_ids": [0]}, "mode_ids"),
        ({"eigenvectors": np.ones((1, 2, 6))}, "n_nodes=1"),
        ({"generalised_mass": -1.0}, "generalised_mass"),
    ],
)
def test_punch_writer_rejects_bad_input(tmp_path, kw, match):
    args = {"node_ids": [1], "eigenvectors": np.ones((1, 1, 6)), "frequencies": [10.0]}
    args.update(kw)
    with pytest.raises(ModeDataError, match=match):
        write_punch_modes(tmp_path / "x.pch", units=SI, frame=Frame(), **args)


# ------------------------------------------------------------- hand-written NASTRAN punch files


def _cards(rows: list[str]) -> str:
    """80-column cards: the 72 data columns exactly as typed, then the sequence number."""
    out = []
    for k, row in enumerate(rows, start=1):
        assert len(row) <= 72, row
        out.append(f"{row:<72}{k:8d}")
    return "\n".join(out) + "\n"


# Typed in the layout of NASTRAN's punch: I10,7X,A1,3(1P,E18.6) for grids, 6H-CONT-,12X,3E18.6
# for rotations; λ = (2π·10)² = 3947.8418 and (2π·25)² = 24674.011 rad²/s².
HAND_PUNCH = [
    "$TITLE   = HAND-WRITTEN SOL 103 SAMPLE",
    "$SUBTITLE=",
    "$LABEL   =",
    "$EIGENVECTOR",
    "$REAL OUTPUT",
    "$SUBCASE ID =           1",
    "$EIGENVALUE =  3.9478418E+03  MODE =     1",
    "         1       G      1.000000E-01      0.000000E+00      2.000000E-01",
    "-CONT-                  3.000000E-03      0.000000E+00     -4.000000E-03",
    "       900       S      7.000000E-01",
    "         5       G      0.000000E+00     -4.000000E-01      0.000000E+00",
    "-CONT-                  0.000000E+00      0.000000E+00      5.000000E-03",
    "$TITLE   = HAND-WRITTEN SOL 103 SAMPLE",
    "$SUBTITLE=",
    "$LABEL   =",
    "$EIGENVECTOR",
    "$REAL OUTPUT",
    "$SUBCASE ID =           1",
    "$EIGENVALUE =  2.4674011E+04  MODE =     2",
    "         5       G      1.500000E+00      0.000000E+00     -2.500000E-01",
    "-CONT-                  0.000000E+00      6.000000E-02      0.000000E+00",
    "         1       G     -1.000000E-01      3.000000E-01      0.000000E+00",
    "-CONT-                  1.000000E-02      0.000000E+00      0.000000E+00",
    "       900       S      1.000000E-01",
    "$TITLE   = HAND-WRITTEN SOL 103 SAMPLE",
    "$SUBTITLE=",
    "$LABEL   =",
    "$ELEMENT STRAIN ENERGIES",
    "$REAL OUTPUT",
    "$SUBCASE ID =           1",
    "$EIGENVALUE =  3.9478418E+03  MODE =     1",
    "        11                 4.000000E+00      1.000000E+00",
]
HAND_SHAPES = {  # grid: rows of (T1 T2 T3 R1 R2 R3) per mode
    1: [[0.1, 0.0, 0.2, 0.003, 0.0, -0.004], [-0.1, 0.3, 0.0, 0.01, 0.0, 0.0]],
    5: [[0.0, -0.4, 0.0, 0.0, 0.0, 0.005], [1.5, 0.0, -0.25, 0.0, 0.06, 0.0]],
}


def _check_hand_sample(raw: RawModeData, path) -> None:
    assert raw.points == (1, 5) and raw.mode_ids == (1, 2) and raw.source == str(path)
    np.testing.assert_allclose(raw.frequencies, 2 * math.pi * np.array([10.0, 25.0]), rtol=1e-7)
    for i, gid in enumerate(raw.points):
        np.testing.assert_array_equal(raw.shapes[i].T, HAND_SHAPES[gid])


def test_hand_written_punch_in_nastran_layout(tmp_path):
    path = tmp_path / "hand.pch"
    path.write_text(_cards(HAND_PUNCH))
    assert all(len(line) == 80 for line in path.read_text().splitlines())
    raw = read_punch_modes(path)
    _check_hand_sample(raw, path)
    modes = _convert(
        raw, INCH, Frame("aft", "z"), station_points={"gimbal": 5}, generalised_mass=1.0
    )
    sq = math.sqrt(SLINCH)
    # mode 2 at grid 5: T1 = 1.5 → tx = −1.5/√κ; T3 = −0.25 → tz = +0.25/√κ; R2 = 0.06 → ry
    np.testing.assert_allclose(
        modes.shape("gimbal")[[0, 2, 4], 1], [-1.5 / sq, 0.25 / sq, 0.06 / (IN * sq)]
    )


def test_free_format_punch_is_tolerated(tmp_path):
    """Extra blanks, tabs, CRLF, D and lower-case exponents, no sequence numbers, short lines."""
    rows = [
        "$EIGENVECTOR",
        "$real output",
        "$SUBCASE ID = 1",
        "$EIGENVALUE = 3947.8418   MODE = 1",
        "1 G  1.0D-01   0  0.2",
        "-CONT-\t3.0d-3 0.0 -4.0e-03",
        "  5  g  0.0 -.4 0.0   12",  # a free-format sequence number is dropped
        "-cont- 0 0 5.0E-03",
        "$EIGENVALUE =2.4674011E+04 MODE=2",
        "     5  G  1.5  0.0  -0.25",
        "-CONT-  0.0   6.0E-02 0.0",
        "1 G -1.0E-01 3.0E-01 0.0",
        "-CONT- 1.0E-02 0.0 0.0",
        "",
    ]
    path = tmp_path / "free.pch"
    path.write_bytes("\r\n".join(rows).encode("ascii"))
    _check_hand_sample(read_punch_modes(path), path)


def test_punch_eight_digit_sequence_and_fortran_exponents(tmp_path):
    rows = [
        "$EIGENVECTOR                                                            12345671",
        "$EIGENVALUE =  3.9478418E+03  MODE =     1                              12345672",
        "         1       G      1.000000-100      2.000000E-01      3.000000E-0112345673",
        "-CONT-                  4.000000+001      5.000000D-01      6.000000E-0112345674",
    ]
    assert all(len(r) == 80 for r in rows)
    path = tmp_path / "seq.pch"
    path.write_text("\n".join(rows) + "\n")
    raw = read_punch_modes(path)
    np.testing.assert_array_equal(raw.shapes[0, :, 0], [1e-100, 0.2, 0.3, 40.0, 0.5, 0.6])


def test_punch_other_blocks_and_bulk_cards_are_skipped(tmp_path):
    rows = [
        "$DISPLACEMENTS",
        "$REAL OUTPUT",
        "$SUBCASE ID =           1",
        "         7       G      1.000000E+00      0.000000E+00      0.000000E+00",
        "-CONT-                  0.000000E+00      0.000000E+00      0.000000E+00",
        *HAND_PUNCH,
        "DMIG    KAAX           0       6       2       0                     102",
        "DMIG*   KAAX                           1               1",
        "*                      1               1 1.000000000D+00",
    ]
    path = tmp_path / "mixed.pch"
    path.write_text(_cards(rows))
    _check_hand_sample(read_punch_modes(path), path)


def _punch_error(tmp_path, rows, **kw) -> str:
    path = tmp_path / "bad.pch"
    path.write_text(_cards(rows))
    with pytest.raises(ModeDataError) as info:
        read_punch_modes(path, **kw)
    msg = str(info.value)
    assert str(path) in msg
    return msg


HEAD = ["$EIGENVECTOR", "$REAL OUTPUT", "$SUBCASE ID =           1"]
EIG1 = "$EIGENVALUE =  3.9478418E+03  MODE =     1"
EIG2 = "$EIGENVALUE =  2.4674011E+04  MODE =     2"
G1 = "         1       G      1.000000E-01      0.000000E+00      2.000000E-01"
G2 = "         2       G      1.000000E-01      0.000000E+00      2.000000E-01"
C = "-CONT-                  3.000000E-03      0.000000E+00     -4.000000E-03"


@pytest.mark.parametrize(
    ("rows", "expected"),
    [
        ([*HEAD, EIG1, G1.replace("1.000000E-01", "1.0000x0E-01"), C], ["line 5", "T1 = '1.0"]),
        ([*HEAD, EIG1, G1, C.replace("-4.000000E-03", "      ")], ["line 6", "3 values"]),
        ([*HEAD, EIG1, G1, G2, C], ["line 6", "grid 1 (line 5) has no -CONT-"]),
        ([*HEAD, EIG1, G1, C, G2], ["line 7", "grid 2", "end of file"]),
        ([*HEAD, EIG1, C], ["line 5", "-CONT- line without a grid line"]),
        ([*HEAD, G1, C], ["line 4", "before any '$EIGENVALUE"]),
        ([*HEAD, EIG1, G1.replace(" G ", " Q "), C], ["line 5", "point type 'Q'"]),
        ([*HEAD, EIG1, "       abc       G      1.0      0.0      0.0", C], ["line 5", "grid"]),
        ([*HEAD, "$EIGENVALUE =  oops  MODE =     1", G1, C], ["line 4", "$EIGENVALUE = <λ"]),
        ([*HEAD, EIG1, G1, C, EIG1, G1, C], ["line 7", "subcase 1 already given at line 4"]),
        ([*HEAD, EIG1, G1, C, G1, C], ["line 8", "grid 1 repeated in mode 1"]),
        ([*HEAD, EIG1, G1, C, EIG2, G2, C], ["line 7", "mode 2", "missing [1], extra [2]"]),
        (["$EIGENVECTOR", "$REAL-IMAGINARY OUTPUT", EIG1, G1, C], ["line 3", "complex"]),
        ([*HEAD, "$EIGENVALUE = (-1.0E+00, 6.2E+01) MODE =     1", G1, C], ["line 4", "complex"]),
        ([*HEAD, "$POINT ID =           1", EIG1, G1, C], ["line 4", "SORT2"]),
        (["$DISPLACEMENTS", "$REAL OUTPUT", G1, C], ["no real eigenvectors", "DISPLACEMENTS"]),
        ([*HEAD, EIG1], ["line 4", "mode 1 has no grid lines"]),
        ([*HEAD[:2], "$SUBCASE ID = one", EIG1, G1, C], ["line 3", "SUBCASE ID"]),
    ],
)  # fmt: skip
def test_malformed_punch_lines(tmp_path, rows, expected):
    msg = _punch_error(tmp_path, rows)
    for part in expected:
        assert part in msg, msg


def test_punch_subcases(tmp_path):
    rows = [
        *HEAD,
        EIG1,
        G1,
        C,
        "$EIGENVECTOR",
        "$REAL OUTPUT",
        "$SUBCASE ID =           2",
        EIG2,
        G2,
        C,
    ]
    msg = _punch_error(tmp_path, rows)
    assert "several subcases [1, 2]" in msg
    path = tmp_path / "bad.pch"
    raw = read_punch_modes(path, subcase=2)
    assert raw.points == (2,) and raw.mode_ids == (2,)
    assert "no eigenvectors for subcase 3" in _punch_error(tmp_path, rows, subcase=3)


def test_rigid_body_modes_must_be_selected_out(tmp_path):
    rows = [*HEAD, "$EIGENVALUE = -1.2000000E-06  MODE =     1", G1, C, EIG2, G1, C]
    path = tmp_path / "rigid.pch"
    path.write_text(_cards(rows))
    raw = read_punch_modes(path)
    assert raw.frequencies[0] == pytest.approx(-math.sqrt(1.2e-6))
    with pytest.raises(ModeDataError, match=r"mode 1 = -0\.00109545.*rigid-body"):
        _convert(raw, SI, Frame(), generalised_mass=1.0)
    modes = _convert(raw.select([2]), SI, Frame(), generalised_mass=1.0)
    assert modes.labels == ("mode2",)
    np.testing.assert_allclose(modes.frequencies, [2 * math.pi * 25.0], rtol=1e-7)
    with pytest.raises(ModeDataError, match="missing"):
        raw.select([3])


# ----------------------------------------------------------------------- missing node / station


@pytest.mark.parametrize("fmt", ["nodes", "punch"])
def test_missing_node_names_station_node_and_file(tmp_path, fmt):
    ids, vec, omega = _random_nodes()
    path = tmp_path / f"m.{fmt}"
    writer = write_node_modes if fmt == "nodes" else write_punch_modes
    writer(path, ids, vec, omega, units=SI)  # data positional, options by keyword, body frame
    raw = read_mode_file(path, fmt)
    with pytest.raises(ModeDataError) as info:
        _convert(raw, SI, Frame(), station_points={"nose": 7, "gimbal": 999}, generalised_mass=1.0)
    msg = str(info.value)
    assert "'gimbal'" in msg and "node 999" in msg and str(path) in msg
    with pytest.raises(ModeDataError, match="node id must be an integer"):
        _convert(raw, SI, Frame(), station_points={"nose": "7"}, generalised_mass=1.0)


# ------------------------------------------------------------------------------ reader errors


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("[modes\n", "not a valid TOML file"),
        (TX, r"missing table \[modes\]"),
        (_toml(MASS), "exactly one of frequency_hz"),
        (_toml(OMEGA, "frequency_hz = [1.0]\n", MASS), "exactly one"),
        # zero modes is a rigid-only delivery; shapes given for modes that do not exist are not
        (_toml("omega = []\n", MASS), r"stations\.a\.tx must have shape \(n_modes=0,\)"),
        (_toml(OMEGA), "generalised_mass is required"),
        (_toml(OMEGA, "generalized_mass = 1.0\n"), "modes.generalized_mass"),
        (_toml("omega = [1.0, 2.0]\n", MASS), r"stations\.a\.tx must have shape \(n_modes=2,\)"),
        (_toml(OMEGA, MASS, stations="[stations.a]\ntx = ['x']\n"), r"stations\.a\.tx must be"),
        (_toml("omega = [true]\n", MASS), "modes.omega must be"),
        (_toml(OMEGA, "generalised_mass = [1.0, 2.0]\n"), "modes.generalised_mass"),
        (_toml(OMEGA, MASS, "labels = [1]\n"), "modes.labels"),
        (_toml(OMEGA, MASS, stations="[stations]\n"), r"\[stations\] is empty"),
        (_toml(OMEGA, MASS, stations="[stations.a]\n"), "none of the keys"),
        (_toml(OMEGA, MASS, stations="[stations.a]\ntw = [1.0]\n"), r"stations\.a\.tw"),
        (_toml(OMEGA, MASS, stations="[stations]\na = 1\n"), "must be a table"),
        (_toml(OMEGA, MASS, top="units = 'SI'\n"), "'units'"),
    ],
)
def test_station_reader_errors(tmp_path, text, match):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ModeDataError, match=match) as info:
        read_station_modes(path)
    assert str(path) in str(info.value)


def _npz(path, **arrays):
    with open(path, "wb") as f:
        np.savez(f, **arrays)
    return path


GOOD = {
    "node_ids": np.array([1, 2]),
    "eigenvectors": np.ones((3, 2, 6)),
    "frequency_hz": np.array([1.0, 2.0, 3.0]),
    "generalised_mass": np.ones(3),
}


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"generalised_mass": None}, r"missing array\(s\) \['generalised_mass'\].*never assumed"),
        ({"phi": np.ones(3)}, r"unknown array\(s\) \['phi'\]"),
        ({"node_ids": np.array([1.0, 2.0])}, "integer array"),
        ({"node_ids": np.array([1, 1])}, "repeat"),
        ({"eigenvectors": np.ones((3, 2, 3))}, r"\(n_modes, n_nodes=2, 6\)"),
        ({"eigenvectors": np.ones((3, 2, 6)) * 1j}, "real float"),
        ({"frequency_hz": np.ones(2)}, r"frequency_hz must have shape \(n_modes=3,\)"),
        ({"damping": np.ones((3, 1))}, "damping"),
        ({"labels": np.array(["a", "b"])}, "labels"),
    ],
)
def test_node_reader_errors(tmp_path, change, match):
    arrays = {**GOOD, **change}
    arrays = {k: v for k, v in arrays.items() if v is not None}
    path = _npz(tmp_path / "bad.npz", **arrays)
    with pytest.raises(ModeDataError, match=match) as info:
        read_node_modes(path)
    assert str(path) in str(info.value)


def test_node_reader_rejects_pickles_and_other_files(tmp_path):
    path = _npz(tmp_path / "obj.npz", **GOOD, labels=np.array(["a", None, "c"], dtype=object))
    with pytest.raises(ModeDataError, match="labels"):
        read_node_modes(path)
    text = tmp_path / "text.npz"
    text.write_text("not an archive")
    with pytest.raises(ModeDataError, match="not a NumPy .npz archive"):
        read_node_modes(text)
    single = tmp_path / "one.npy"
    np.save(single, np.ones(3))
    with pytest.raises(ModeDataError, match="single array"):
        read_node_modes(single)


def test_node_scalar_generalised_mass_and_bytes_labels(tmp_path):
    path = _npz(
        tmp_path / "ok.npz",
        **{**GOOD, "generalised_mass": np.array(2.0)},
        labels=np.array([b"a", b"b", b"c"]),
    )
    raw = read_node_modes(path)
    np.testing.assert_array_equal(raw.generalised_mass, [2.0, 2.0, 2.0])
    assert raw.labels == ("a", "b", "c")
    np.testing.assert_allclose(raw.frequencies, 2 * math.pi * np.array([1.0, 2.0, 3.0]))


@pytest.mark.parametrize("fmt", MODE_FORMATS)
def test_missing_file(tmp_path, fmt):
    with pytest.raises(ModeDataError, match="not found") as info:
        read_mode_file(tmp_path / "absent.file", fmt)
    assert "absent.file" in str(info.value)


def test_unknown_format(tmp_path):
    with pytest.raises(ModeDataError, match="unknown mode-file format 'op2'"):
        read_mode_file(tmp_path / "x.op2", "op2")  # type: ignore[arg-type]


def test_raw_mode_data_is_frozen(tmp_path):
    raw = read_station_modes(DATA / "two_station_inch.toml")
    assert not raw.shapes.flags.writeable and not raw.frequencies.flags.writeable
    with pytest.raises(AttributeError):
        raw.source = "other"  # type: ignore[misc]
    with pytest.raises(ModeDataError, match="shapes must have shape"):
        RawModeData(
            frequencies=[1.0],
            generalised_mass=None,
            damping=None,
            labels=None,
            points=("a",),
            shapes=np.zeros((2, 6, 1)),
            source="x",
            format="stations",
        )
