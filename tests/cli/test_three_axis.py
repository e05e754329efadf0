"""``rocketlin margins --three-axis`` and ``rocketlin report --three-axis``."""

from __future__ import annotations

from pathlib import Path

import pytest

from rocketlin.cli import EXIT_CRITERIA, EXIT_OK, main

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ROOT / "vehicles" / "heavy_launcher.toml"
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"


def test_margins_three_axis_prints_coupled_loops_and_multiloop_margins(capsys):
    """Lift-off of the heavy launcher (four gimballed engines: roll authority): the coupled
    loops and the simultaneous margins at the actuator inputs (3 channels) and at the sensor
    outputs (two gyros and the IMU per axis: 9 channels) are printed."""
    code = main(["margins", str(HEAVY), "--slice", "liftoff", "--three-axis", "-q",
                 "--no-summary"])  # fmt: skip
    out = capsys.readouterr().out
    assert code in (EXIT_OK, EXIT_CRITERIA)
    assert "liftoff (t = 2 s) · coupled three-axis" in out
    assert "actuator inputs (3 channels" in out and "sensor outputs (9 channels" in out
    for axis in ("pitch", "yaw", "roll"):
        assert any(line.strip().startswith(axis) for line in out.splitlines()[-12:])


def test_single_engine_vehicle_has_no_three_axis_slices(capsys):
    """The quick-start vehicle steers with one engine on the axis: no roll authority, so no
    three-axis loop — nothing more is printed, and the planar verdict stands."""
    plain = main(["margins", str(QUICKSTART), "--slice", "35", "-q"])
    capsys.readouterr()
    code = main(["margins", str(QUICKSTART), "--slice", "35", "--three-axis", "-q"])
    out = capsys.readouterr().out
    assert code == plain and "coupled three-axis" not in out


@pytest.mark.slow
def test_report_three_axis_section(tmp_path):
    out = tmp_path / "r"
    main(["report", str(HEAVY), "--slices", "liftoff", "--three-axis", "-q", "--out", str(out),
          "--format", "html"])  # fmt: skip
    html = (out / "index.html").read_text()
    assert "Three-axis coupled loops" in html and "actuator inputs" in html
