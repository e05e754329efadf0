"""A seeded, uniformly random sample of the generated mutants, per group of glob patterns.

Usage: ``python .ci/mutation_sample.py SEED SIZE PATTERN [PATTERN ...]``

Prints, one a line, ``SIZE`` mutant names drawn without replacement (``random.Random(SEED)``)
from the mutants whose name matches one of the glob PATTERNs, in name order (all of them when
there are at most SIZE). The mutants must have been generated (``mutmut results --all true``
lists them after any ``mutmut run``). A sample estimates a module's score when its whole
population cannot be checked in the time: ``.ci/mutation_score.py --population PATTERN`` then
states the binomial 95 % interval of the killed fraction.
"""

from __future__ import annotations

import fnmatch
import random
import subprocess
import sys


def main(seed: str, size: str, *patterns: str) -> int:
    out = subprocess.run(
        [sys.executable, "-m", "mutmut", "results", "--all", "true"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    names = sorted(
        n
        for n in (line.strip().rpartition(": ")[0] for line in out.splitlines())
        if n and any(fnmatch.fnmatch(n, p) for p in patterns)
    )
    k = min(int(size), len(names))
    for name in sorted(random.Random(int(seed)).sample(names, k)):
        print(name)
    return 0 if names else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
