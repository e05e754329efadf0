"""``rocketlin baseline``: the committed baselines of the example vehicles hold, and a changed gain
fails the check naming the margins that moved."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest
import tomli_w

from rocketlin.cli import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK, main

ROOT = Path(__file__).resolve().parents[2]
BASELINES = ROOT / "tests" / "data" / "baselines"


def perturbed_quickstart(tmp_path: Path, *, axis: str = "pitch", scale: float = 1.25) -> Path:
    """quickstart.toml with the scheduled kp and kd of ``axis`` scaled, mode files absolute."""
    src = ROOT / "vehicles" / "quickstart.toml"
    doc = tomllib.loads(src.read_text())
    gains = doc["controller"]["schedule"][axis]
    for k in ("kp", "kd"):
        gains[k] = [scale * g for g in gains[k]]
    for s in doc["slices"]:
        s["modes"]["file"] = str((src.parent / s["modes"]["file"]).resolve())
    out = tmp_path / "quickstart_perturbed.toml"
    out.write_text(tomli_w.dumps(doc))
    return out


@pytest.mark.parametrize(("vehicle", "baseline"), [("quickstart", "quickstart.toml"),
                                                   ("heavy_launcher", "heavy_launcher.json")])  # fmt: skip
def test_committed_baselines_hold(vehicle, baseline, capsys):
    code = main(
        ["baseline", "check", str(ROOT / "vehicles" / f"{vehicle}.toml"), str(BASELINES / baseline)]
    )
    out = capsys.readouterr().out
    assert code == EXIT_OK, out
    assert "baseline check passed" in out


def test_a_scaled_gain_fails_the_check_and_names_the_moved_margins(tmp_path, capsys):
    """kp and kd scaled by 1.25 scale L by 1.25 exactly: every gain margin moves by
    20·log10(1.25) = 1.938 dB (rigid GM down, aero GM up) in pitch; yaw is untouched."""
    path = perturbed_quickstart(tmp_path)
    code = main(["baseline", "check", str(path), str(BASELINES / "quickstart.toml")])
    out = capsys.readouterr().out
    assert code == EXIT_CRITERIA
    assert "baseline check FAILED" in out
    rows = [
        line.split()
        for line in out.splitlines()
        if line.split()[:1] in (["liftoff"], ["max-q"], ["burnout"])
    ]
    moved = {(r[0], r[1], r[2]) for r in rows if r[-1] == "MOVED"}
    assert ("liftoff", "pitch", "rigid_gain_margin") in moved
    assert ("liftoff", "pitch", "aero_gain_margin") in moved
    assert not any(axis == "yaw" for _, axis, _ in moved)
    dgm = 20 * math.log10(1.25)
    rigid = next(r for r in rows if r[:3] == ["liftoff", "pitch", "rigid_gain_margin"])
    aero = next(r for r in rows if r[:3] == ["liftoff", "pitch", "aero_gain_margin"])
    # columns: slice axis item baseline(value unit) current(value unit) change(value unit) …
    assert rigid[8] == "dB" and float(rigid[7]) == pytest.approx(-dgm, abs=2e-3)
    assert float(aero[7]) == pytest.approx(dgm, abs=2e-3)


def test_save_then_check_round_trip(tmp_path, capsys):
    vehicle = str(ROOT / "vehicles" / "quickstart.toml")
    target = tmp_path / "ci" / "qs.json"
    assert main(["baseline", "save", vehicle, "-o", str(target), "--slices", "max-q", "--axes", "pitch",
                 "--tol-db", "0.5"]) == EXIT_OK  # fmt: skip
    assert "1 loops" in capsys.readouterr().out
    assert main(["baseline", "check", vehicle, str(target), "--all"]) == EXIT_OK
    out = capsys.readouterr().out
    assert "max-q" in out and "liftoff" not in out.split("---")[-1].split("baseline check")[0]
    # the perturbed vehicle moves max-q pitch gain margins by 1.94 dB > 0.5 dB
    assert (
        main(["baseline", "check", str(perturbed_quickstart(tmp_path)), str(target)])
        == EXIT_CRITERIA
    )


def test_bad_input_exits_2(tmp_path, capsys):
    vehicle = str(ROOT / "vehicles" / "quickstart.toml")
    assert main(["baseline", "check", vehicle, str(tmp_path / "none.toml")]) == EXIT_BAD_INPUT
    assert "not found" in capsys.readouterr().err
    assert main(["baseline", "save", vehicle, "-o", str(tmp_path / "b.txt")]) == EXIT_BAD_INPUT
    assert (
        main(["baseline", "save", vehicle, "-o", str(tmp_path / "b.toml"), "--axes", "roll,pitchh"])
        == EXIT_BAD_INPUT
    )
    assert (
        main(["baseline", "save", vehicle, "-o", str(tmp_path / "b.toml"), "--slices", "orbit"])
        == EXIT_BAD_INPUT
    )
    err = capsys.readouterr().err
    assert "pitchh" in err and "orbit" in err
