"""The ``rocketlin validate`` command: output, exit codes, help."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from rocketlin.cli import EXIT_BAD_INPUT, EXIT_OK, main
from rocketlin.vehicle import load_vehicle, slice_summary

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", ["quickstart", "heavy_launcher"])
def test_validate_prints_one_row_per_slice(name, capsys):
    path = ROOT / "vehicles" / f"{name}.toml"
    assert main(["validate", str(path)]) == EXIT_OK
    out = capsys.readouterr().out
    vehicle = load_vehicle(path)
    for s in vehicle.slices:
        summ = slice_summary(vehicle, s)
        row = next(line for line in out.splitlines() if line.strip().startswith(s.name))

        def shown(x):  # the table never prints "-0.0000" for a value that rounds to zero
            return f"{x:.4f}".replace("-0.0000", "0.0000")

        assert shown(summ.mu_alpha) in row and shown(summ.mu_c) in row
        assert f"{summ.mode_frequencies_hz[0]:.2f}" in row
    assert out.rstrip().endswith("valid")


def test_validate_bad_file_exits_2_with_the_key_path(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    text = (
        (ROOT / "vehicles" / "quickstart.toml")
        .read_text()
        .replace('system = "SI"', 'system = "furlongs"')
    )
    bad.write_text(text)
    assert main(["validate", str(bad)]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "units.system" in err and "furlongs" in err and "Traceback" not in err


def test_help_and_entry_point():
    for args in (["--help"], ["validate", "--help"]):
        done = subprocess.run(
            [sys.executable, "-m", "rocketlin", *args], capture_output=True, text=True, check=False
        )
        assert done.returncode == 0 and "usage: rocketlin" in done.stdout
    done = subprocess.run(
        [sys.executable, "-m", "rocketlin"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 2 and "COMMAND" in done.stderr


def test_slice_summary_against_hand_computation():
    """μ_α = N_α(x_cp − x_cg)/I_yy and μ_c = Σ T_k (x_cg − x_k)/I_yy from the raw slice values."""
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    s = v.slices[1]
    i_yy = s.mass.inertia[1, 1]
    n_alpha = s.qbar * s.aero.ref_area * s.aero.cn_alpha
    expected_mu_a = n_alpha * (s.aero.x_cp - s.mass.cg[0]) / i_yy
    eng = v.engine("main")
    expected_mu_c = s.thrust["main"] * (s.mass.cg[0] - eng.position[0]) / i_yy
    summ = slice_summary(v, s)
    assert summ.mu_alpha == pytest.approx(expected_mu_a, rel=1e-12)
    assert summ.mu_c == pytest.approx(expected_mu_c, rel=1e-12)
