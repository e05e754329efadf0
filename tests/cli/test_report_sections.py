"""``rocketlin report --dispersions DIR --simulate`` adds both sections to the report."""

from __future__ import annotations

from pathlib import Path

from rocketlin.cli import EXIT_BAD_INPUT, main

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = str(ROOT / "vehicles" / "quickstart.toml")


def test_report_with_dispersion_and_simulation_sections(tmp_path):
    disp = tmp_path / "disp"
    assert main(
        ["dispersions", QUICKSTART, "--cases", "6", "--serial", "--out", str(disp), "--quiet"]
    ) in (0, 1)
    out = tmp_path / "rep"
    code = main(["report", QUICKSTART, "-o", str(out), "--slices", "max-q", "--axes", "pitch",
                 "--format", "html", "--dispersions", str(disp), "--simulate", "-q"])  # fmt: skip
    assert code in (0, 1)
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
