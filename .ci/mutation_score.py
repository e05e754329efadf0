"""Mutation score of a finished ``mutmut run``, net of the listed equivalent mutants.

Usage: ``python .ci/mutation_score.py RATCHET_FILE EQUIVALENTS_FILE [PATTERN ...]``

Reads every mutant's status from ``mutmut results --all true`` and keeps those whose name
matches one of the glob PATTERNs (all when none is given). Equivalent mutants are the rows
``| `name` | `mutated line` | why |`` of EQUIVALENTS_FILE: a listed mutant counts only while
``mutmut show name`` still contains the mutated line (function edits renumber mutants; a stale
row fails the run so it is re-justified instead of silently excusing another mutant). Score =
(killed + timeout) / (checked − equivalent survivors). Exits 1 when a selected mutant was not
checked, when a row is stale, or when the score is below the ratchet (first number in
RATCHET_FILE).
"""

from __future__ import annotations

import fnmatch
import pathlib
import re
import subprocess
import sys

KILLED = {"killed", "timeout", "caught by type check"}


def mutmut(*args: str) -> str:
    return subprocess.run(
        [sys.executable, "-m", "mutmut", *args], check=True, capture_output=True, text=True
    ).stdout


def equivalents(path: pathlib.Path) -> dict[str, str]:
    rows = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        m = re.match(r"\|\s*`([^`]+__mutmut_\d+)`\s*\|\s*`(.+?)`\s*\|", line)
        if m:
            rows[m[1]] = m[2]
    return rows


def main(ratchet_file: str, equivalents_file: str, *patterns: str) -> int:
    status = {}
    for line in mutmut("results", "--all", "true").splitlines():
        name, _, st = line.strip().rpartition(": ")
        if name and (not patterns or any(fnmatch.fnmatch(name, p) for p in patterns)):
            status[name] = st
    listed = equivalents(pathlib.Path(equivalents_file))
    ok = True
    equivalent = set()
    for name, line in listed.items():
        if name not in status:
            continue
        if status[name] in KILLED:
            continue  # a test kills it now: the row is obsolete but harmless
        if line not in mutmut("show", name):
            print(f"mutation: equivalent {name} no longer mutates `{line}`: re-check the list")
            ok = False
            continue
        equivalent.add(name)
    unchecked = sorted(n for n, s in status.items() if s == "not checked")
    if unchecked:
        print(f"mutation: {len(unchecked)} selected mutants were not checked, e.g. {unchecked[0]}")
        ok = False
    killed = sum(s in KILLED for s in status.values())
    survivors = sorted(n for n, s in status.items() if s not in KILLED and n not in equivalent)
    tested = len(status) - len(equivalent) - len(unchecked)
    score = killed / tested if tested > 0 else 0.0
    floor = float(pathlib.Path(ratchet_file).read_text().split()[0])
    for name in survivors:
        print(f"  survived: {name} ({status[name]})")
    print(f"mutation: {killed} killed of {tested} ({len(status)} selected, {len(equivalent)} "
          f"listed equivalent): score {score:.1%} (ratchet {floor:.1%})")  # fmt: skip
    return 0 if ok and tested > 0 and score >= floor else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
