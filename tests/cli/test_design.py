"""``rocketlin design``: exit codes, summary, written vehicle file."""

import shutil
import tomllib
from pathlib import Path

import tomli_w

from rocketlin.cli import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK, main
from rocketlin.design import check_design
from rocketlin.vehicle import load_vehicle

QUICK = Path("vehicles/quickstart.toml")


def test_design_writes_a_vehicle_that_meets_the_criteria(tmp_path, capsys):
    out = tmp_path / "designed.toml"
    code = main(["design", str(QUICK), "--axes", "pitch", "--out", str(out), "--json",
                 str(tmp_path / "d.json")])  # fmt: skip
    text = capsys.readouterr().out
    assert code == EXIT_OK, text
    assert "all criteria met" in text and "binding" in text and "kp" in text
    v = load_vehicle(out)
    assert v.controller.schedule is not None and v.controller.filters
    assert all(c.passed for c in check_design(v, axes=("pitch",), drift_frequency=0.05))
    assert (tmp_path / "d.json").read_text().startswith("{")
    # the file says how to regenerate it: every option of the command, one design note
    assert v.description.endswith(
        "controller designed by rocketlin design --method pd --objective bandwidth"
        " --midpoints 1 --axes pitch"
    )
    assert v.description.count("controller designed by") == 1


def test_unmet_criteria_exit_1(tmp_path, capsys):
    shutil.copytree(QUICK.parent / "quickstart_modes", tmp_path / "quickstart_modes")
    doc = tomllib.loads(QUICK.read_text())
    doc["criteria"] = {"phase_margin_deg": 75.0}
    src = tmp_path / "hard.toml"
    src.write_text(tomli_w.dumps(doc))
    code = main(["design", str(src), "--axes", "pitch", "--midpoints", "0"])
    assert code == EXIT_CRITERIA
    assert "criteria NOT met" in capsys.readouterr().out


def test_bad_input_exit_2(capsys):
    assert main(["design", str(QUICK), "--axes", "roll"]) == EXIT_BAD_INPUT
    assert main(["design", "no/such/vehicle.toml"]) == EXIT_BAD_INPUT
    capsys.readouterr()
