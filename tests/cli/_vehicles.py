"""Copies of the quick-start vehicle with other criteria, for exit-code tests."""

from __future__ import annotations

import tomllib
from pathlib import Path

import tomli_w

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "vehicles" / "quickstart.toml"


def quickstart_with_criteria(tmp_path: Path, name: str = "strict", **criteria: float) -> Path:
    """The quick-start vehicle with ``criteria`` overriding its own; mode paths made absolute."""
    doc = tomllib.loads(QUICKSTART.read_text())
    doc.setdefault("criteria", {}).update(criteria)
    for s in doc["slices"]:
        s["modes"]["file"] = str((QUICKSTART.parent / s["modes"]["file"]).resolve())
    out = tmp_path / f"{name}.toml"
    out.write_text(tomli_w.dumps(doc))
    return out


def strict_quickstart(tmp_path: Path) -> Path:
    """A phase-margin requirement of 80° that no slice meets: criteria violated (exit 1)."""
    return quickstart_with_criteria(tmp_path, phase_margin_deg=80.0)
