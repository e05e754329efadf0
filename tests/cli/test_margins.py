"""``rocketlin margins``: the classified margin table on the terminal."""

from __future__ import annotations

from pathlib import Path

from rocketlin.analysis.vehicle import slice_margins
from rocketlin.cli import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK, main
from rocketlin.vehicle import load_vehicle

from ._vehicles import strict_quickstart

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"


def test_margins_prints_every_classified_margin_of_the_slice(capsys):
    code = main(["margins", str(QUICKSTART), "--slice", "35", "--axes", "pitch"])
    out = capsys.readouterr().out
    v = load_vehicle(QUICKSTART)
    r = slice_margins(v, v.slice_at(35.0), axis="pitch")
    assert code == (0 if r.passed else EXIT_CRITERIA)
    assert out.splitlines()[0].startswith("max-q (t = 35 s) pitch")
    lines = out.splitlines()
    for m in r.report.classified.modes:
        row = next(line for line in lines if line.strip().startswith(m.name))
        assert f"{m.stabilisation})" in row
        assert ("FAIL" in row) != next(
            x for x in r.report.verdicts if x.name.startswith(m.name)
        ).passed
    pm = next(line for line in lines if line.strip().startswith("rigid phase margin"))
    assert f"{r.report.classified.rigid_phase_margin_deg:.1f}°" in pm
    assert "closed-loop stability" in out and "slice  t [s]" not in out  # no summary for one loop


def test_margins_all_slices_with_summary(capsys, tmp_path):
    code = main(["margins", str(strict_quickstart(tmp_path)), "-q"])
    out = capsys.readouterr().out
    assert code == EXIT_CRITERIA
    assert out.count("(t = ") == 6 and "('!': criterion violated)" in out
    assert out.rstrip().endswith("criteria violated")


def test_the_committed_quickstart_meets_its_criteria(capsys):
    assert main(["margins", str(QUICKSTART), "-q"]) == EXIT_OK
    assert capsys.readouterr().out.rstrip().endswith("all criteria met")


def test_unknown_slice_exits_2(capsys):
    assert main(["margins", str(QUICKSTART), "--slice", "12.5"]) == EXIT_BAD_INPUT
    assert "no slice '12.5'" in capsys.readouterr().err
