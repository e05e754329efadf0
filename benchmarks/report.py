"""Main-job speed: ``rocketlin report`` of the example vehicles, end to end, as a user runs it.

    python benchmarks/report.py                       # both vehicles, best of 3, cold and warm
    python benchmarks/report.py --repeat 1 --tree /path/to/before --tree .   # before/after
    python benchmarks/report.py --report-args "--every 0"   # without the flight-grid margins

Each run is a fresh ``python -m rocketlin report VEHICLE --out TMP -q`` subprocess (imports,
margins, figures, HTML, PDF, JSON, CSV; the exit code is ignored: a failing vehicle is still a
full report). Two runs per tree and vehicle:

- **cold**: an empty figure cache (``ROCKETLIN_CACHE_DIR`` a new folder): every chart is drawn,
  as on a first run or after a code change;
- **warm**: the same command again with that cache: what a rerun with unchanged data costs
  (a tree without the figure cache simply draws again).

Each tree's ``rocketlin`` package is byte-compiled first (``compileall``), as an installed
package is: an environment with ``PYTHONDONTWRITEBYTECODE`` set would otherwise compile every
module of it again in every run (about a second here). ``--no-compile`` skips that.

Reported per tree, vehicle and kind: the best wall-clock time and the CPU time of that run (the
process and its children: the figure workers), seconds. With several ``--tree`` the trees are
interleaved in every repeat (before, after, before, after, ...), so a change of the machine's
load hits both sides alike; the ratio column is each tree's best wall time over the first
tree's.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VEHICLES = ("quickstart", "heavy_launcher")


def time_report(
    tree: Path, vehicle: str, extra: tuple[str, ...] = (), cache: Path | None = None
) -> tuple[float, float]:
    """(wall, cpu) seconds of one report run of ``vehicle`` from checkout ``tree``.

    ``extra`` are further ``rocketlin report`` options (e.g. ``("--every", "0")``); ``cache``
    the figure cache folder (None: a new empty one, removed after the run)."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = cache if cache is not None else Path(tmp) / "cache"
        env = {**os.environ, "PYTHONPATH": str(tree), "OPENBLAS_NUM_THREADS": "1",
               "ROCKETLIN_CACHE_DIR": str(folder)}  # fmt: skip
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "rocketlin", "report",
                        str(tree / "vehicles" / f"{vehicle}.toml"), "--out", str(Path(tmp) / "r"), "-q", *extra],
                       cwd=tree, env=env, stdout=subprocess.DEVNULL, check=False)  # fmt: skip
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--tree", action="append", type=Path, default=None,
                   help="checkout(s) to time, interleaved (default: this one)")  # fmt: skip
    p.add_argument("--vehicles", nargs="+", default=list(VEHICLES))
    p.add_argument("--cold-only", action="store_true", help="skip the warm-cache runs")
    p.add_argument("--no-compile", action="store_true",
                   help="do not byte-compile the trees' rocketlin packages first")  # fmt: skip
    p.add_argument(
        "--report-args",
        default="",
        metavar="ARGS",
        help='further options of rocketlin report, one string (e.g. "--every 0")',
    )
    args = p.parse_args(argv)
    extra = tuple(args.report_args.split())
    trees = [t.resolve() for t in (args.tree or [ROOT])]
    kinds = ("cold",) if args.cold_only else ("cold", "warm")
    if not args.no_compile:
        for tree in trees:
            subprocess.run([sys.executable, "-m", "compileall", "-q", str(tree / "rocketlin")],
                           check=False, stdout=subprocess.DEVNULL)  # fmt: skip
    runs: dict[tuple, list] = {}
    for _ in range(args.repeat):
        for v in args.vehicles:
            for tree in trees:
                with tempfile.TemporaryDirectory() as tmp:
                    cache = Path(tmp) / "cache"
                    for kind in kinds:  # cold fills the cache the warm run reads
                        runs.setdefault((tree, v, kind), []).append(
                            time_report(tree, v, extra, cache)
                        )
    print(f"{'tree':<28} {'vehicle':<16} {'cache':<5} {'wall [s]':>9} {'cpu [s]':>9} {'ratio':>6}"
          f"   (best of {args.repeat}; {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f};"
          f" report args {' '.join(extra) or 'none'};"
          f" {'not ' if args.no_compile else ''}byte-compiled)")  # fmt: skip
    for v in args.vehicles:
        for kind in kinds:
            base = min(runs[(trees[0], v, kind)])[0]
            for tree in trees:
                wall, cpu = min(runs[(tree, v, kind)])
                print(f"{str(tree)[-28:]:<28} {v:<16} {kind:<5} {wall:9.2f} {cpu:9.2f}"
                      f" {wall / base:6.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
