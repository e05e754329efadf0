"""``rocketlin report --dispersions DIR --simulate`` adds both sections to the report."""

from __future__ import annotations

import json
from pathlib import Path

from rocketlin.cli import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK, main

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = str(ROOT / "vehicles" / "quickstart.toml")


def test_report_with_dispersion_and_simulation_sections(tmp_path):
    """Both sections appear, and each exit code is the verdict it reports: the dispersion run's
    from the per-case pass fractions it wrote, the report's from the loop's own verdicts."""
    from rocketlin.analysis.vehicle import vehicle_margins
    from rocketlin.vehicle import load_vehicle

    disp = tmp_path / "disp"
    code = main(
        ["dispersions", QUICKSTART, "--cases", "6", "--serial", "--out", str(disp), "--quiet"]
    )
    summary = json.loads((disp / "summary.json").read_text())
    all_cases_pass = all(s["fraction_passed"] == 1.0 for s in summary["slices"])
    assert summary["slices"] and code == (EXIT_OK if all_cases_pass else EXIT_CRITERIA)
    out = tmp_path / "rep"
    code = main(["report", QUICKSTART, "-o", str(out), "--slices", "max-q", "--axes", "pitch",
                 "--format", "html", "--dispersions", str(disp), "--simulate", "-q"])  # fmt: skip
    (nominal,) = vehicle_margins(load_vehicle(QUICKSTART), axes=("pitch",), slices=["max-q"])
    assert code == (EXIT_OK if nominal.report.passed else EXIT_CRITERIA)
    html = (out / "index.html").read_text()
    assert "<h2>Dispersions</h2>" in html and "Time-domain simulation" in html


def test_report_with_a_missing_dispersion_folder_is_bad_input(tmp_path):
    code = main(
        [
            "report",
            QUICKSTART,
            "-o",
            str(tmp_path / "r"),
            "--dispersions",
            str(tmp_path / "none"),
            "-q",
        ]
    )
    assert code == EXIT_BAD_INPUT
