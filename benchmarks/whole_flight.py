"""Benchmark: the heavy launcher's whole-flight margins (every slice, pitch and yaw: 14 loops).

Times :func:`rocketlin.analysis.vehicle_margins` on ``vehicles/heavy_launcher.toml`` (loop
assembly included) and, separately, the loop assembly alone (``tvc_loop`` for the 14 loops), so
that the analysis' share is visible. Best of ``--repeat``, wall clock and CPU time of the
process (``time.process_time``: a loaded machine inflates the wall clock by the other
processes' share of the cores, much less the CPU time). BLAS is held to one thread (set before
NumPy loads), as in the CLI's dispersion workers.

Run:  python benchmarks/whole_flight.py [--repeat 5] [--threads 1]
"""

from __future__ import annotations

import argparse
import os


def _args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--threads", type=int, default=1, help="BLAS threads (set before numpy loads)")
    return p.parse_args()


ARGS = _args() if __name__ == "__main__" else None
if ARGS is not None:
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(ARGS.threads)

import time  # noqa: E402
from pathlib import Path  # noqa: E402

from rocketlin.analysis import vehicle_margins  # noqa: E402
from rocketlin.loops import tvc_loop  # noqa: E402
from rocketlin.vehicle import load_vehicle  # noqa: E402

VEHICLE = Path(__file__).resolve().parents[1] / "vehicles" / "heavy_launcher.toml"


def best_of(fun, repeat):
    walls, cpus = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fun()
        cpus.append(time.process_time() - c)
        walls.append(time.perf_counter() - t)
    return min(walls), min(cpus)


def main(args) -> None:
    vehicle = load_vehicle(VEHICLE)
    axes = ("pitch", "yaw")
    results = vehicle_margins(vehicle, axes=axes)  # warm-up (imports, caches)
    loops = len(results)
    t_all = best_of(lambda: vehicle_margins(vehicle, axes=axes), args.repeat)
    t_loops = best_of(
        lambda: [tvc_loop(vehicle, s, axis=a) for s in vehicle.slices for a in axes], args.repeat
    )
    print(f"heavy launcher, {loops} loops; BLAS threads {args.threads}; best of {args.repeat};"
          f" load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")  # fmt: skip
    print(f"{'':28} {'wall [s]':>9} {'CPU [s]':>9}")
    print(f"{'vehicle_margins (all)':28} {t_all[0]:>9.3f} {t_all[1]:>9.3f}")
    print(f"{'  of which loop assembly':28} {t_loops[0]:>9.3f} {t_loops[1]:>9.3f}")
    print(f"{'  analysis':28} {t_all[0] - t_loops[0]:>9.3f} {t_all[1] - t_loops[1]:>9.3f}")
    failed = [r for r in results if r.report is None]
    print(f"slices failed: {len(failed)}; stable loops: "
          f"{sum(bool(r.report and r.report.stable) for r in results)} of {loops}")  # fmt: skip


if __name__ == "__main__":
    main(ARGS)
