"""Fraction of a fresh Monte Carlo set meeting the dispersed criteria, per slice and axis.

Runs the vehicle's dispersion specification (found beside the vehicle file, or ``--spec``) with
a seed different from the one the robust design samples from (``--seed``, default 20261217),
``--cases`` per slice and axis, in this process (the machine is shared), and prints for each
(slice, axis) the fraction of cases that are closed-loop stable and the fraction meeting every
dispersed criterion, with the criteria most often violated. Give several vehicle files (e.g. a
controller before and after a robust design) to compare them on the same cases.

    python benchmarks/design_dispersions.py vehicles/quickstart.toml --cases 1000
    python benchmarks/design_dispersions.py before.toml after.toml --spec vehicles/quickstart.dispersions.toml
"""

from __future__ import annotations

import argparse
import os
import time
from collections import Counter
from dataclasses import replace

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def fractions(path: str, spec_path: str | None, cases: int, seed: int, axes) -> list[tuple]:
    import numpy as np

    from rocketlin.dispersions import (
        NicholsGrid,
        SerialExecutor,
        load_dispersion_spec,
        load_vehicle_with_dispersions,
        run_dispersions,
    )

    if spec_path:
        from rocketlin.vehicle import load_vehicle

        vehicle, spec = load_vehicle(path), load_dispersion_spec(spec_path)
    else:
        vehicle, spec = load_vehicle_with_dispersions(path)
        if spec is None:
            raise SystemExit(f"{path}: no dispersion specification beside it (give --spec FILE)")
    spec = replace(spec, seed=seed, sampling="random")
    res = run_dispersions(vehicle, spec, cases=cases, axes=axes, executor=SerialExecutor(),
                          nichols=NicholsGrid(enabled=False))  # fmt: skip
    rows = []
    for s in vehicle.slices:
        for axis in axes:
            d = res.get(s.name, axis)
            bad = Counter()  # failed cases whose margin is below its dispersed requirement
            failed = ~np.asarray(d.passed, dtype=bool)  # (a verdict a case lacks is no violation)
            for name, req in d.required.items():
                x = np.asarray(d.metrics.get(name, ()), dtype=float)
                if x.shape == failed.shape:
                    bad[name] = int(np.sum(failed & np.isfinite(x) & (x < req)))
            worst = ", ".join(f"{m} {n}" for m, n in bad.most_common(3) if n)
            rows.append((s.name, axis, d.n_cases, d.fraction_stable, d.fraction_passed, worst))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("vehicles", nargs="+")
    ap.add_argument("--spec", default=None)
    ap.add_argument("--cases", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=20261217)
    ap.add_argument("--axes", default="pitch", help="comma-separated (default pitch)")
    args = ap.parse_args()
    axes = tuple(a for a in args.axes.split(",") if a)
    for path in args.vehicles:
        t0 = time.perf_counter()
        rows = fractions(path, args.spec, args.cases, args.seed, axes)
        print(f"\n{path}: {args.cases} fresh cases per slice and axis (seed {args.seed}),"
              f" {time.perf_counter() - t0:.0f} s")  # fmt: skip
        print(f"{'slice':>10} {'axis':>5} {'cases':>6} {'stable':>8} {'met':>8}  most violated")
        for name, axis, n, fs, fp, worst in rows:
            print(f"{name:>10} {axis:>5} {n:6d} {100 * fs:7.1f}% {100 * fp:7.1f}%  {worst}")


if __name__ == "__main__":
    main()
