"""The ``rocketlin dispersions`` command: a short run, resume, exit codes, bad specifications."""

from __future__ import annotations

import io
import json
import logging
import sys
from pathlib import Path

import pytest

from rocketlin.cli import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK, build_parser, main
from rocketlin.dispersions import load_results

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ROOT / "vehicles" / "heavy_launcher.toml"
QUICK = ROOT / "vehicles" / "quickstart.toml"


def test_short_run_prints_statistics_and_writes_the_folder(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["dispersions", str(HEAVY), "--cases", "4", "--slice", "liftoff", "--serial",
            "--out", str(out), "--seed", "5", "--no-nichols"]  # fmt: skip
    rc = main(args)
    captured = capsys.readouterr()
    res = load_results(out)
    s = res.get("liftoff", "pitch")
    assert rc == (EXIT_OK if s.fraction_passed == 1.0 else EXIT_CRITERIA)
    assert "4 random cases (seed 5)" in captured.out
    assert "liftoff (t = 2 s, pitch): 4 cases" in captured.out
    assert "rigid_phase_margin_deg" in captured.out
    assert captured.err == ""  # no progress bar when stderr is not a terminal
    summary = json.loads((out / "summary.json").read_text())
    assert summary["slices"][0]["n_cases"] == 4 and summary["slices"][0]["slice"] == "liftoff"
    assert main(args) == rc  # resumed: nothing left to do, same verdict
    assert load_results(out).get("liftoff").equals(s)


def test_bad_specification_exits_2_naming_the_key_before_any_work(tmp_path, capsys):
    spec = tmp_path / "bad.toml"
    spec.write_text(
        "[dispersions]\n[[dispersions.parameters]]\ntarget = 'aero.n_alpha'\n"
        "distribution = 'normal'\nmean = 1.0\nstd = -0.1\n"
    )
    out = tmp_path / "run"
    rc = main(["dispersions", str(HEAVY), "--spec", str(spec), "--out", str(out), "--serial"])
    err = capsys.readouterr().err
    assert rc == EXIT_BAD_INPUT and "parameters[0]" in err and "std" in err
    assert "Traceback" not in err and not out.exists()
    spec.write_text(
        "[dispersions]\nunits = 'SI'\n[[dispersions.parameters]]\ntarget = 'mass.mass'\n"
        "apply = 'offset'\ndistribution = 'uniform'\nlow = -1e7\nhigh = 0.0\n"
    )
    rc = main(["dispersions", str(HEAVY), "--spec", str(spec), "--out", str(out), "--serial"])
    err = capsys.readouterr().err
    assert rc == EXIT_BAD_INPUT and "whole-vehicle mass" in err and not out.exists()


def test_vehicle_without_a_specification_exits_2(tmp_path, capsys):
    import tomllib

    import tomli_w

    doc = tomllib.loads(QUICK.read_text())  # a copy with no spec beside it
    for s in doc["slices"]:
        s["modes"]["file"] = str(QUICK.parent / s["modes"]["file"])
    bare = tmp_path / "bare.toml"
    bare.write_text(tomli_w.dumps(doc))
    rc = main(["dispersions", str(bare), "--out", str(tmp_path / "run")])
    assert rc == EXIT_BAD_INPUT and "no dispersion specification" in capsys.readouterr().err


def test_help_lists_the_options():
    text = build_parser()._subparsers._group_actions[0].choices["dispersions"].format_help()
    for opt in ("--cases", "--slice", "--scheduler", "--workers", "--seed", "--out", "--quiet",
                "--fresh", "--sampling", "--spec"):  # fmt: skip
        assert opt in text


def test_scheduler_address_runs_on_dask_with_the_serial_results(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    common = ["dispersions", str(HEAVY), "--cases", "4", "--slice", "liftoff", "--no-nichols"]
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:  # fmt: skip
        main([*common, "--scheduler", cluster.scheduler_address, "--out", str(tmp_path / "d")])
    main([*common, "--serial", "--out", str(tmp_path / "s")])
    capsys.readouterr()
    assert (
        load_results(tmp_path / "d")
        .get("liftoff")
        .equals(load_results(tmp_path / "s").get("liftoff"))
    )


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_on_a_terminal_and_quiet(tmp_path, monkeypatch, capsys):
    args = ["dispersions", str(HEAVY), "--cases", "3", "--slice", "liftoff", "--serial",
            "--no-nichols", "--fresh", "--out", str(tmp_path / "r")]  # fmt: skip
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    main(args)
    assert "dispersions: 100%" in term.getvalue() and "3/3" in term.getvalue()
    term = _Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    main([*args, "--quiet"])
    assert term.getvalue() == ""
    capsys.readouterr()


def test_at_disperses_between_the_slices_and_marks_the_point(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["dispersions", str(QUICK), "--cases", "3", "--at", "50", "--serial", "--out",
               str(out), "--no-nichols"])  # fmt: skip
    captured = capsys.readouterr()
    s = load_results(out).get("t=50s", "pitch")
    assert rc == (EXIT_OK if s.fraction_passed == 1.0 else EXIT_CRITERIA)
    assert s.interpolated and s.t == 50.0 and s.n_cases == 3
    assert "t=50s (t = 50 s, interpolated between slices, pitch): 3 cases" in captured.out
    assert [x.slice_name for x in load_results(out).slices] == ["t=50s"]


@pytest.mark.parametrize(("at", "message"), [("soon", "--at: flight times in s"),
                                             ("99", "outside the slices")])  # fmt: skip
def test_at_a_bad_time_exits_2(tmp_path, capsys, at, message):
    rc = main(["dispersions", str(QUICK), "--cases", "2", "--at", at, "--serial", "--out",
               str(tmp_path / "run")])  # fmt: skip
    assert rc == EXIT_BAD_INPUT and message in capsys.readouterr().err
