"""Benchmark: dispersed cases per second, serial vs process pool vs Dask, and against mode count.

Workload: the heavy launcher's max-q̄ slice, pitch loop (vehicles/heavy_launcher.toml with the
example specification beside it: 11 dispersed parameters, 40 draws per case, seed 2024), each
case = apply the draws, build the plant (all modes unless truncated), assemble and break the
TVC loop, the complete margin analysis against the dispersed criteria, and the stored Nichols
response. Every run is checked to give results identical to the serial run.

1. Executors, all modes: serial (this process, one BLAS thread), the local process pool
   (``ProcessExecutor``, ``--workers`` processes, default all cores) and a Dask
   ``LocalCluster`` on loopback (``--workers`` worker processes × 1 thread). Wall time includes
   starting the pool (not the Dask cluster, started beforehand: a user's cluster is already up).
   Cases/s per core = cases/s / workers.
2. Mode count: serial runs with the plant truncated to the lowest k pitch-plane bending modes
   (``PlantOptions(n_modes=k)``), reporting loop states and cases/s.

Run:  python benchmarks/dispersions.py [--cases 1000] [--workers 2] [--modes 0 2 4 8]
      [--mode-cases 100] [--no-dask]
"""

from __future__ import annotations

import argparse
import os


def _args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cases", type=int, default=1000, help="cases of the executor comparison")
    p.add_argument(
        "--workers", type=int, default=None, help="pool / Dask workers (default: all cores)"
    )
    p.add_argument("--modes", type=int, nargs="+", default=[0, 2, 4, 8], help="pitch modes kept")
    p.add_argument("--mode-cases", type=int, default=100, help="cases per mode-count run")
    p.add_argument("--no-dask", action="store_true")
    return p.parse_args()


ARGS = _args() if __name__ == "__main__" else None
if ARGS is not None:  # one BLAS thread in this process too, before NumPy loads
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = "1"

import logging  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from rocketlin.dispersions import (  # noqa: E402
    DaskExecutor,
    ProcessExecutor,
    SerialExecutor,
    available_cores,
    load_vehicle_with_dispersions,
    run_dispersions,
)
from rocketlin.loops import LoopOptions  # noqa: E402
from rocketlin.plant import PlantOptions  # noqa: E402

VEHICLE = Path(__file__).resolve().parents[1] / "vehicles" / "heavy_launcher.toml"
SLICE = "max-q"


def _timed(vehicle, spec, cases, executor, **kw):
    t0 = time.perf_counter()
    res = run_dispersions(vehicle, spec, cases=cases, slices=SLICE, executor=executor, **kw)
    return res, time.perf_counter() - t0


def executors(vehicle, spec, cases: int, workers: int, dask: bool) -> None:
    rows = []
    cpu = time.process_time()
    serial, t = _timed(vehicle, spec, cases, SerialExecutor())
    cpu = time.process_time() - cpu
    rows.append(("serial", 1, t, True, os.getloadavg()[0]))
    pooled, t = _timed(vehicle, spec, cases, ProcessExecutor(max_workers=workers))
    rows.append(
        (f"process pool ({workers})", workers, t, pooled.equals(serial), os.getloadavg()[0])
    )
    if dask:
        from distributed import Client, LocalCluster

        with LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, silence_logs=logging.ERROR,
        ) as cluster, Client(cluster, set_as_default=False) as client:  # fmt: skip
            dres, t = _timed(vehicle, spec, cases, DaskExecutor(client=client))
        rows.append(
            (
                f"Dask LocalCluster ({workers}×1)",
                workers,
                t,
                dres.equals(serial),
                os.getloadavg()[0],
            )
        )
    s = serial.get(SLICE)
    print(
        f"\nheavy launcher, slice {SLICE}, pitch, all modes: {cases} cases "
        f"({len(s.columns)} draws each), {100 * s.fraction_stable:.1f} % stable, "
        f"{100 * s.fraction_passed:.1f} % meet every criterion"
    )
    print(
        f"{'executor':<26} {'workers':>7} {'wall [s]':>9} {'cases/s':>8} {'per core':>9} "
        f"{'load':>5}  same as serial"
    )
    for name, w, t, same, load in rows:
        rate = cases / t
        print(
            f"{name:<26} {w:>7} {t:>9.2f} {rate:>8.1f} {rate / w:>9.1f} {load:>5.1f}  "
            f"{'yes' if same else 'NO'}"
        )
    print(
        "(load: 1-minute load average after the run; above the core count other work shared "
        f"the cores. Serial CPU time: {1e3 * cpu / cases:.1f} ms/case)"
    )


def modes(vehicle, spec, counts, cases: int) -> None:
    print(f"\nserial, {cases} cases per row, plant truncated to the lowest k pitch bending modes")
    print(
        f"{'k modes':>7} {'states':>7} {'wall [s]':>9} {'cases/s':>8} {'ms/case':>8} {'CPU ms/case':>12}"
    )
    for k in [*counts, None]:
        opts = LoopOptions(plant=PlantOptions(n_modes=k))
        cpu = time.process_time()
        res, t = _timed(vehicle, spec, cases, SerialExecutor(), loop_options=opts)
        cpu = time.process_time() - cpu
        states = res.get(SLICE).nominal["n_states"]
        label = "all (8)" if k is None else str(k)
        print(
            f"{label:>7} {states:>7} {t:>9.2f} {cases / t:>8.1f} {1e3 * t / cases:>8.1f} "
            f"{1e3 * cpu / cases:>12.1f}"
        )


def main() -> None:
    vehicle, spec = load_vehicle_with_dispersions(VEHICLE)
    workers = ARGS.workers or available_cores()
    print(f"{available_cores()} cores available; BLAS held to one thread per process")
    executors(vehicle, spec, ARGS.cases, workers, not ARGS.no_dask)
    modes(vehicle, spec, ARGS.modes, ARGS.mode_cases)


if __name__ == "__main__":
    main()
