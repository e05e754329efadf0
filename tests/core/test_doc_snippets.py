"""Every code snippet in the user documentation parses: TOML (tomllib), Python (compile), YAML
(when PyYAML is installed), and every ``rocketlin`` command of a shell snippet by the CLI's own
argument parser — so a renamed option or sub-command cannot survive in the docs."""

from __future__ import annotations

import re
import shlex
import tomllib
from pathlib import Path

import pytest

from rocketlin.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]
PAGES = sorted(
    [ROOT / "README.md", ROOT / "CONTRIBUTING.md", *(ROOT / "vehicles").glob("*.md")]
    + [p for p in (ROOT / "docs").rglob("*.md") if "_build" not in p.parts]
)
_FENCE = re.compile(r"^```([\w-]+)\n(.*?)^```", flags=re.S | re.M)


def _blocks(lang: str) -> list[tuple[str, str]]:
    out = []
    for page in PAGES:
        if page.exists():
            text = page.read_text(encoding="utf-8")
            for i, (kind, body) in enumerate(_FENCE.findall(text)):
                if kind == lang:
                    out.append((f"{page.relative_to(ROOT)} #{i}", body))
    return out


def test_the_pages_have_snippets_of_each_kind():
    kinds = {k for page in PAGES if page.exists()
             for k, _ in _FENCE.findall(page.read_text(encoding="utf-8"))}  # fmt: skip
    assert {"toml", "python", "bash"} <= kinds


@pytest.mark.parametrize(("where", "body"), _blocks("toml"))
def test_toml_snippets_parse(where, body):
    tomllib.loads(body)


@pytest.mark.parametrize(("where", "body"), _blocks("python"))
def test_python_snippets_compile(where, body):
    compile(body, where, "exec")


@pytest.mark.parametrize(("where", "body"), _blocks("yaml"))
def test_yaml_snippets_parse(where, body):
    yaml = pytest.importorskip("yaml")
    yaml.safe_load(body)


def _commands(body: str) -> list[list[str]]:
    """The ``rocketlin`` command lines of a shell snippet (continuations joined, comments,
    ``&&`` / ``;`` / ``|`` chains and ``|| true`` split off), as argument lists."""
    joined = re.sub(r"\\\n\s*", " ", body)
    out = []
    for line in joined.splitlines():
        for part in re.split(r"&&|\|\||;|\|", line):
            words = shlex.split(part, comments=True)
            for k, w in enumerate(words):
                if w.endswith("rocketlin") or w == "rocketlin":
                    out.append(words[k + 1 :])
                    break
                if w in ("-m",) and k + 1 < len(words) and words[k + 1] == "rocketlin":
                    out.append(words[k + 2 :])
                    break
    return [c for c in out if c]


def test_every_documented_rocketlin_command_parses():
    parser = build_parser()
    seen = 0
    for where, body in _blocks("bash") + _blocks("yaml"):
        for argv in _commands(body):
            try:
                parser.parse_args(argv)
            except SystemExit as exc:  # argparse's error exit
                pytest.fail(f"{where}: `rocketlin {' '.join(argv)}` does not parse ({exc})")
            seen += 1
    assert seen >= 4
