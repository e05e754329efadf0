"""The shipped example vehicles: copied by ``rocketlin examples`` and loadable from the copy."""

from __future__ import annotations

from pathlib import Path

import pytest

from rocketlin.cli import main
from rocketlin.errors import RocketlinError
from rocketlin.examples import copy_examples, example_names
from rocketlin.vehicle import load_vehicle

REPO = Path(__file__).resolve().parents[2]


def test_the_examples_are_the_repository_vehicles():
    expected = sorted(
        p.stem for p in (REPO / "vehicles").glob("*.toml") if ".dispersions" not in p.name
    )
    assert example_names() == expected
    assert {"quickstart", "heavy_launcher"} <= set(example_names())


def test_copied_examples_load_like_the_originals(tmp_path):
    written = copy_examples(tmp_path / "v")
    assert [p.stem for p in written] == example_names()
    for path in written:
        copy = load_vehicle(path)
        original = load_vehicle(REPO / "vehicles" / path.name)
        assert copy.name == original.name
        assert [s.t for s in copy.slices] == [s.t for s in original.slices]
        for a, b in zip(copy.slices, original.slices, strict=True):
            assert a.modes.frequencies.tolist() == b.modes.frequencies.tolist()
    assert (tmp_path / "v" / "quickstart.dispersions.toml").is_file()


def test_copy_refuses_to_overwrite_unless_asked(tmp_path):
    copy_examples(tmp_path)
    with pytest.raises(RocketlinError, match="would overwrite"):
        copy_examples(tmp_path)
    copy_examples(tmp_path, overwrite=True)


def test_cli_examples_prints_the_vehicle_files(tmp_path, capsys):
    assert main(["examples", str(tmp_path / "ex")]) == 0
    out = capsys.readouterr().out.split()
    assert sorted(Path(p).name for p in out) == sorted(f"{n}.toml" for n in example_names())
    assert main(["examples", str(tmp_path / "ex")]) == 2  # refuses to overwrite: bad input
