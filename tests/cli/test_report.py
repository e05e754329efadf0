"""``rocketlin report``: the report folder, exit codes, progress output and bad input."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import tomli_w

from rocketlin.cli import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK, main

from ._vehicles import strict_quickstart

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"


def lenient_quickstart(tmp_path: Path) -> Path:
    """quickstart.toml with requirements of 0 (liftoff is stable with positive margins), mode files
    absolute."""
    doc = tomllib.loads(QUICKSTART.read_text())
    doc["criteria"] = {k: 0.0 for k in ("rigid_gain_margin_db", "aero_gain_margin_db", "phase_margin_deg",
                                             "flex_gain_margin_db", "flex_phase_margin_deg",
                                             "slosh_gain_margin_db", "slosh_phase_margin_deg",
                                             "delay_margin_s", "disk_margin_db")}  # fmt: skip
    for s in doc["slices"]:
        s["modes"]["file"] = str((QUICKSTART.parent / s["modes"]["file"]).resolve())
    out = tmp_path / "lenient.toml"
    out.write_text(tomli_w.dumps(doc))
    return out


def test_report_writes_the_folder_and_exits_1_on_violated_criteria(tmp_path, capsys):
    out = tmp_path / "rep"
    code = main(["report", str(strict_quickstart(tmp_path)), "--out", str(out), "--slices",
                 "liftoff,burnout", "--format", "html,json", "--axes", "pitch"])  # fmt: skip
    stdout = capsys.readouterr().out
    doc = json.loads((out / "margins.json").read_text())
    assert code == EXIT_CRITERIA and doc["passed"] is False
    assert [(r["slice_name"], r["axis"]) for r in doc["results"]] == [
        ("liftoff", "pitch"),
        ("burnout", "pitch"),
    ]
    assert (out / "index.html").is_file() and not (out / "report.pdf").exists()
    assert sorted(p.name for p in out.glob("slice_*.html")) == [
        "slice_00_liftoff.html",
        "slice_02_burnout.html",
    ]
    assert "criteria violated" in stdout and str(out) in stdout


def test_report_exits_0_when_every_criterion_is_met(tmp_path, capsys):
    vehicle = lenient_quickstart(tmp_path)
    code = main(
        ["report", str(vehicle), "--out", str(tmp_path / "r"), "--slices", "1", "--format", "csv"]
    )
    assert code == EXIT_OK, capsys.readouterr().out
    assert (tmp_path / "r" / "margins.csv").read_text().count("\n") == 3  # header + pitch + yaw


def test_default_folder_is_reports_vehicle_name(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    main(["report", str(QUICKSTART), "--slices", "max-q", "--format", "json", "--axes", "yaw"])
    doc = json.loads((tmp_path / "reports" / "quickstart" / "margins.json").read_text())
    assert [(r["slice_name"], r["axis"]) for r in doc["results"]] == [("max-q", "yaw")]


def test_axis_without_controller_is_bad_input(tmp_path, capfd):
    """--axes roll on a vehicle with no roll gains: exit 2, one line, no warning, nothing written."""
    code = main(["report", str(QUICKSTART), "--out", str(tmp_path / "r"), "--slices", "liftoff",
                 "--axes", "pitch,roll", "--format", "json,html"])  # fmt: skip
    cap = capfd.readouterr()
    assert code == EXIT_BAD_INPUT
    assert "--axes roll" in cap.err and "no gains for axis 'roll'" in cap.err
    assert "Warning" not in cap.err and len(cap.err.strip().splitlines()) == 1
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [(["--format", "html,docx"], "--format"), (["--axes", "pitch,sideways"], "--axes"),
     (["--slices", "orbit"], "no slice 'orbit'")],
)  # fmt: skip
def test_bad_options_exit_2(tmp_path, capsys, args, message):
    assert main(["report", str(QUICKSTART), "--out", str(tmp_path / "r"), *args]) == EXIT_BAD_INPUT
    assert message in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_bad_vehicle_exits_2(tmp_path, capsys):
    assert (
        main(["report", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "r")])
        == EXIT_BAD_INPUT
    )
    assert "missing.toml" in capsys.readouterr().err


@pytest.fixture(scope="module")
def quickstart_main_job(tmp_path_factory):
    """The README's main job, ``rocketlin report vehicles/quickstart.toml`` (default 5 s flight
    grid), run once in a subprocess whose stderr is a pipe."""
    out = tmp_path_factory.mktemp("main_job") / "r"
    return subprocess.run(
        [sys.executable, "-m", "rocketlin", "report", str(QUICKSTART), "--out", str(out),
         "--format", "json"], capture_output=True, text=True, check=False,
    )  # fmt: skip


def test_not_a_terminal_means_no_progress_bar(quickstart_main_job):
    """stderr is a pipe here: a multi-slice run prints no progress bar and nothing else."""
    assert quickstart_main_job.returncode in (EXIT_OK, EXIT_CRITERIA)
    assert quickstart_main_job.stderr == ""


def test_the_readme_main_job_meets_every_criterion_over_the_whole_flight(quickstart_main_job):
    """The exit code is the whole-flight verdict (slices and every interpolated grid point and
    event): the committed quick-start controller must meet every criterion between the slices
    too (measured: worst margin rigid GM 6.11 dB against 6 dB at max-q; issue 19 owns the
    controller)."""
    assert quickstart_main_job.returncode == EXIT_OK, quickstart_main_job.stdout
    assert "all criteria met over the whole flight" in quickstart_main_job.stdout


@pytest.mark.parametrize(
    "cmd", [["report"], ["margins"], ["baseline"], ["baseline", "save"], ["baseline", "check"]]
)
def test_help_of_every_command(cmd, capsys):
    with pytest.raises(SystemExit) as exc:
        main([*cmd, "--help"])
    assert exc.value.code == 0 and capsys.readouterr().out.startswith("usage: rocketlin")


def test_progress_bar_on_a_terminal_and_quiet(quickstart_tty):
    bar, quiet = quickstart_tty
    assert "margins" in bar and "/6" in bar
    assert quiet == ""


@pytest.fixture
def quickstart_tty():
    """stderr of a margins run under a fake terminal, with and without --quiet."""
    import io

    from rocketlin.report.progress import progress_bar

    class Tty(io.StringIO):
        def isatty(self):
            return True

    outs = []
    for quiet in (False, True):
        s = Tty()
        with progress_bar(6, description="margins", quiet=quiet, stream=s) as advance:
            for _ in range(6):
                advance()
        outs.append(s.getvalue())
    return outs
