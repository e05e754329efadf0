"""The ``rocketlin simulate`` command: outputs, files, exit codes."""

from __future__ import annotations

import json
import shutil
import tomllib
from pathlib import Path

import pytest
import tomli_w

from rocketlin.cli import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK, main

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"


def test_simulate_writes_plots_and_checks_margins(tmp_path, capsys):
    out = tmp_path / "sim"
    args = ["simulate", str(QUICKSTART), "--from", "33", "--to", "37", "--modes", "0"]
    code = main([*args, "--dt", "0.002", "-o", str(out), "--injection"])
    text = capsys.readouterr().out
    assert code == EXIT_OK, text
    assert "default 1-cosine gust" in text and "bounded" in text
    assert "injection at max-q (t = 35 s): agrees" in text
    assert {p.name for p in out.iterdir()} == {
        "simulation.png",
        "injection.png",
        "simulation.json",
        "index.html",
    }
    doc = json.loads((out / "simulation.json").read_text())
    assert doc["window"] == [33.0, 37.0] and not doc["diverged"]


def test_simulate_with_a_wind_file_and_no_plots(tmp_path, capsys):
    wind = tmp_path / "wind.toml"
    wind.write_text("[profile]\ntimes = [30.0, 33.0]\nspeed = [0.0, 12.0]\n")
    code = main(
        [
            "simulate",
            str(QUICKSTART),
            "--from",
            "30",
            "--to",
            "34",
            "--modes",
            "0",
            "--wind",
            str(wind),
            "--no-plots",
        ]
    )
    text = capsys.readouterr().out
    assert code == EXIT_OK and f"wind file {wind}" in text and "wrote" not in text


def test_a_diverging_run_exits_1(tmp_path, capsys):
    doc = tomllib.loads(QUICKSTART.read_text())
    # no attitude feedback: the aerodynamic instability (μ_α > 0 around max q) diverges
    del doc["controller"]["schedule"]
    doc["controller"]["pitch"]["kp"] = 0.0
    shutil.copytree(ROOT / "vehicles" / "quickstart_modes", tmp_path / "quickstart_modes")
    path = tmp_path / "weak.toml"
    path.write_text(tomli_w.dumps(doc))
    args = ["simulate", str(path), "--from", "25", "--to", "55", "--modes", "0", "--dt", "0.002"]
    args.append("--no-plots")
    code = main(args)
    out = capsys.readouterr().out
    assert code == EXIT_CRITERIA and "DIVERGED" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [(["--from", "40", "--to", "30"], "need --to > --from"), (["--modes", "-1"], "--modes")],
)
def test_bad_arguments_exit_2(args, message, capsys):
    assert main(["simulate", str(QUICKSTART), *args, "--no-plots"]) == EXIT_BAD_INPUT
    assert message in capsys.readouterr().err
