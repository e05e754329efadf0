"""Benchmark: margins over the whole flight (``rocketlin.analysis.flight_margins``).

Workload: every loop (pitch and yaw by default) of a vehicle on a grid of ``--every`` s between
its slices plus the flight events, each point interpolated by the vehicle layer's rule and
analysed completely (crossings, certificate, classification, criteria). Reports the wall time of
building the interpolator and of the analysis, the number of (time, axis) points, the cost per
point, and the worst margin over the flight with its time.

Run:  python benchmarks/flight_margins.py [vehicles/heavy_launcher.toml] [--every 5]
      [--axes pitch,yaw]
"""

from __future__ import annotations

import argparse
import os
import time


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("vehicle", nargs="?", default="vehicles/heavy_launcher.toml")
    p.add_argument("--every", type=float, default=5.0, help="grid step, s")
    p.add_argument("--axes", default="pitch,yaw")
    a = p.parse_args()
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from rocketlin.analysis import flight_margins
    from rocketlin.vehicle import load_vehicle

    v = load_vehicle(a.vehicle)
    axes = tuple(x for x in a.axes.split(",") if x)
    t0 = time.perf_counter()
    fm = flight_margins(v, step=a.every, axes=axes)
    dt = time.perf_counter() - t0
    n = len(fm.points)
    print(fm.summary())
    print(f"{n} (time, axis) points in {dt:.1f} s: {1000 * dt / n:.0f} ms per point")


if __name__ == "__main__":
    main()
