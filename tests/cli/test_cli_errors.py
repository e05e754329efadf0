"""The command line's answers to bad input and awkward outputs (issue 15): one line, exit 2, no
traceback, no leftovers; permissions kept; quiet on a closed pipe; plain help; one spelling."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from rocketlin.cli import EXIT_BAD_INPUT, EXIT_OK, build_parser, main

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"
ENV = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1"}


def _leftovers(folder: Path) -> list[str]:
    return [p.name for p in folder.iterdir() if ".tmp-" in p.name or ".old-" in p.name]


def test_output_under_a_file_is_a_clean_error(tmp_path, capsys):
    blocker = tmp_path / "plain.txt"
    blocker.write_text("not a folder")
    code = main(["report", str(QUICKSTART), "--out", str(blocker / "report"), "--slices", "liftoff",
                 "--axes", "pitch", "--format", "json", "-q"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert (
        err.startswith("rocketlin: error: cannot write the report folder")
        and "Traceback" not in err
    )
    assert _leftovers(tmp_path) == []


def test_failure_while_moving_into_place_leaves_nothing(tmp_path, capsys, monkeypatch):
    import rocketlin.report.writer as writer

    def refuse(tmp, out):
        raise PermissionError(13, "Permission denied", str(out))

    monkeypatch.setattr(writer, "_move_into_place", refuse)
    code = main(["report", str(QUICKSTART), "--out", str(tmp_path / "r"), "--slices", "liftoff",
                 "--axes", "pitch", "--format", "json,csv", "-q"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT and "Permission denied" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_rewrite_keeps_the_folder_permissions(tmp_path, capsys):
    out = tmp_path / "r"
    args = ["report", str(QUICKSTART), "--out", str(out), "--slices", "liftoff", "--axes", "pitch",
            "--format", "json", "-q"]  # fmt: skip
    assert main(args) == EXIT_OK
    os.chmod(out, 0o750)
    assert main(args) == EXIT_OK
    assert stat.S_IMODE(out.stat().st_mode) == 0o750
    assert _leftovers(tmp_path) == []


def test_new_folder_follows_the_umask(tmp_path, capsys):
    old = os.umask(0o027)
    try:
        assert main(["report", str(QUICKSTART), "--out", str(tmp_path / "r"), "--slices", "liftoff",
                     "--axes", "pitch", "--format", "json", "-q"]) == EXIT_OK  # fmt: skip
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "r").stat().st_mode) == 0o750


def test_closed_pipe_is_quiet():
    # the reader exits before the first line is written: every write meets a closed pipe
    cmd = (f"{sys.executable} -m rocketlin margins {QUICKSTART} --slices liftoff --axes pitch -q"
           " | head -c 0")  # fmt: skip
    proc = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True,
                          env=ENV, cwd=ROOT, timeout=300)  # fmt: skip
    assert proc.stderr == "", proc.stderr


@pytest.mark.parametrize(
    "command", ["report", "margins", "baseline save", "dispersions", "validate"]
)
def test_help_is_plain_text(command, capsys):
    with pytest.raises(SystemExit):
        main([*command.split(), "--help"])
    text = capsys.readouterr().out
    assert "``" not in text and "`" not in text and ":func:" not in text


@pytest.mark.parametrize(
    "command", [["report"], ["margins"], ["baseline", "save"], ["dispersions"]]
)
def test_one_spelling_with_aliases(command):
    parser = build_parser()
    extra = ["-o", "x.toml"] if command[-1] == "save" else []
    for spelling in (
        ["--slices", "liftoff", "--axes", "pitch"],
        ["--slice", "liftoff", "--axis", "pitch"],
    ):
        args = parser.parse_args([*command, str(QUICKSTART), *extra, *spelling])
        assert args.slices == ["liftoff"] and args.axes == ["pitch"]


def test_validate_counts_read_as_english(capsys):
    assert main(["validate", str(QUICKSTART)]) == EXIT_OK
    out = capsys.readouterr().out
    assert "1 engine," in out and "1 engines" not in out
    assert "-0.0000" not in out


def test_a_model_error_names_the_vehicle_file(tmp_path, capsys):
    """A model the exact sampled-data engine refuses (multi-rate, issue 16) is a one-line error
    that leads with the vehicle file, names the keys and exits 2."""
    text = QUICKSTART.read_text()
    text = text.replace(
        "[controller]\n",
        '[controller]\nsampling = "exact"\nsample_rate = 50.0\nattitude_sample_rate = 25.0\n',
        1,
    )
    import shutil

    shutil.copytree(QUICKSTART.parent / "quickstart_modes", tmp_path / "quickstart_modes")
    vehicle = tmp_path / "multirate.toml"
    vehicle.write_text(text)
    code = main(["design", str(vehicle), "-o", str(tmp_path / "designed.toml")])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert err.startswith(f"rocketlin: error: {vehicle}: ")
    assert "multi-rate" in err and "attitude_sample_rate" in err and "Traceback" not in err
    assert err.count("\n") == 1
    assert not (tmp_path / "designed.toml").exists()
