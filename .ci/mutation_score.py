"""Mutation score of a finished ``mutmut run``, net of the listed equivalent mutants.

Usage: ``python .ci/mutation_score.py RATCHET_FILE EQUIVALENTS_FILE [--allow-unchecked]
[--names FILE] [PATTERN ...]``

Reads every mutant's status from ``mutmut results --all true`` and keeps those whose name
matches one of the glob PATTERNs (all when none is given). Equivalent mutants are the rows
``| `function` | `mutated code` | why |`` of EQUIVALENTS_FILE (function: the mutant name without
its ``__mutmut_N``; mutated code: text of the mutant's added line). A survivor is equivalent
when its ``mutmut show`` diff adds a line containing a listed text of its function, so the list
survives renumbering when a function is edited, and a new survivor is never excused by an old
row. Score = (killed + timeout) / (checked − equivalent survivors). Exits 1 when a selected
mutant was not checked (unless ``--allow-unchecked``: a time-bounded run) or when the score is
below the ratchet (first number in RATCHET_FILE). Rows no survivor matches are reported.

``--names FILE`` keeps only the mutants listed in FILE (one a line: a seeded random sample drawn
by ``.ci/mutation_sample.py``), so mutants checked by earlier runs do not bias a sample. A table
gives each module's mutants, checked, equivalent and killed counts, its score and the exact
(Clopper-Pearson) binomial 95 % interval of the killed fraction: for a random sample, the
interval of the module's whole-population score; for a complete module, the score is exact.
"""

from __future__ import annotations

import collections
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


def equivalents(path: pathlib.Path) -> list[tuple[str, str]]:
    rows = []
    for line in path.read_text(encoding="utf-8").splitlines():
        m = re.match(r"\|\s*`([\w.ǁ]+)`\s*\|\s*`(.+?)`\s*\|", line)
        if m:
            rows.append((m[1], m[2]))
    return rows


def added_lines(name: str) -> list[str]:
    diff = mutmut("show", name).splitlines()
    return [x[1:] for x in diff if x.startswith("+") and not x.startswith("+++")]


def interval(k: int, n: int) -> tuple[float, float]:
    """Exact (Clopper-Pearson) two-sided 95 % interval of a binomial fraction k/n."""
    from scipy.stats import beta

    lo = 0.0 if k == 0 else float(beta.ppf(0.025, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(0.975, k + 1, n - k))
    return lo, hi


def module_of(name: str) -> str:
    return re.split(r"\.x[_ǁ]", name, maxsplit=1)[0]


def table(status: dict[str, str], population: dict[str, int], equivalent: set[str]) -> None:
    groups = collections.defaultdict(list)
    for name in status:
        groups[module_of(name)].append(name)
    print("| module | mutants | checked | equivalent | killed / tested | score | 95 % interval |")
    print("|---|---|---|---|---|---|---|")
    for mod in sorted(groups):
        names = groups[mod]
        checked = [n for n in names if status[n] != "not checked"]
        if not checked:
            continue
        eq = [n for n in checked if n in equivalent]
        killed = sum(status[n] in KILLED for n in checked)
        tested = len(checked) - len(eq)
        score = f"{killed / tested:.1%}" if tested else "-"
        lo, hi = interval(killed, tested) if tested else (0.0, 1.0)
        n_all = population.get(mod, len(names))
        kind = "complete" if len(checked) == n_all else f"sample of {n_all}"
        print(f"| {mod} | {n_all} | {len(checked)} ({kind}) | {len(eq)} | {killed} / {tested} |"
              f" {score} | {lo:.1%} – {hi:.1%} |")  # fmt: skip


def main(ratchet_file: str, equivalents_file: str, *args: str) -> int:
    allow_unchecked = "--allow-unchecked" in args
    args = [a for a in args if a != "--allow-unchecked"]
    only = None
    if "--names" in args:
        i = args.index("--names")
        only = set(pathlib.Path(args[i + 1]).read_text(encoding="utf-8").split())
        del args[i : i + 2]
    patterns = tuple(args)
    status, population = {}, collections.Counter()
    for line in mutmut("results", "--all", "true").splitlines():
        name, _, st = line.strip().rpartition(": ")
        if name and (not patterns or any(fnmatch.fnmatch(name, p) for p in patterns)):
            population[module_of(name)] += 1
            if only is None or name in only:
                status[name] = st
    rows = equivalents(pathlib.Path(equivalents_file))
    ok = True
    equivalent, used = set(), set()
    for name, st in status.items():
        if st in KILLED or st == "not checked":
            continue
        function = re.sub(r"__mutmut_\d+$", "", name)
        texts = [(f, t) for f, t in rows if f == function]
        if not texts:
            continue
        added = added_lines(name)
        hit = next(((f, t) for f, t in texts if any(t in line for line in added)), None)
        if hit is not None:
            equivalent.add(name)
            used.add(hit)
    for f, t in rows:
        mine = [st for n, st in status.items() if n.startswith(f + "__mutmut_")]
        if (f, t) not in used and mine and "not checked" not in mine:
            print(f"mutation: no survivor of {f} adds `{t}` (killed now, or the code moved)")
    unchecked = sorted(n for n, s in status.items() if s == "not checked")
    if unchecked:
        print(f"mutation: {len(unchecked)} selected mutants were not checked, e.g. {unchecked[0]}")
        ok = ok and allow_unchecked
    killed = sum(s in KILLED for s in status.values())
    survivors = sorted(n for n, s in status.items()
                       if s not in KILLED and s != "not checked" and n not in equivalent)  # fmt: skip
    tested = len(status) - len(equivalent) - len(unchecked)
    score = killed / tested if tested > 0 else 0.0
    floor = float(pathlib.Path(ratchet_file).read_text().split()[0])
    for name in survivors:
        print(f"  survived: {name} ({status[name]})")
    table(status, population, equivalent)
    print(f"mutation: {killed} killed of {tested} ({len(status)} selected, {len(equivalent)} "
          f"listed equivalent): score {score:.1%} (ratchet {floor:.1%})")  # fmt: skip
    return 0 if ok and tested > 0 and score >= floor else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
