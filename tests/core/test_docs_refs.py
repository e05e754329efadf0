"""Docstrings and notebooks cite the project's own documentation, never developer notes."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
THEORY = REPO / "docs" / "theory"


def _sources():
    yield from (REPO / "rocketlin").rglob("*.py")
    yield from (REPO / "notebooks").glob("*.ipynb")
    yield from (REPO / "vehicles").glob("*.md")


def test_no_reference_to_developer_notes_remains():
    bad = [
        f"{p.relative_to(REPO)}:{k}"
        for p in _sources()
        for k, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
        if re.search(r"domain[ ._-]?(md|notes)", line, flags=re.IGNORECASE)
    ]
    assert bad == []


def test_every_cited_docs_page_exists():
    cited = {
        m.group(1)
        for p in _sources()
        for m in re.finditer(r"docs/(theory/[a-z_]+\.md)", p.read_text(encoding="utf-8"))
    }
    assert cited, "the package should cite its theory pages"
    missing = sorted(c for c in cited if not (REPO / "docs" / c).is_file())
    assert missing == []
