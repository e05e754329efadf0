"""Benchmark: multi-loop disk margins of the heavy launcher's three-axis loop, rocketlin against
python-control (slycot's ab13md μ upper bound), and the per-slice three-axis pipeline.

Workload: vehicles/heavy_launcher.toml at lift-off, broken at cmd.pitch, cmd.yaw and cmd.roll at
once (3 × 3 L). python-control needs a rational loop: both tools get the 8th-order Padé state
space on the same log grid of ``--points`` points in 0.1–100 rad/s; the results must agree
(relative 1e-6). Then rocketlin alone, with the exact delays and its own pole-clustered grid plus
local refinement, and the complete :func:`three_axis_margins` of the slice (three coupled
loop-at-a-time analyses, the 3-channel actuator-input and 9-channel sensor-output margins,
σ data). One BLAS thread; best of ``--repeat``.

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/multiloop.py [--points 400] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _best(f, repeat):
    out, best = None, np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return out, best


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--points", type=int, default=400)
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args()

    import control

    from rocketlin.analysis import multiloop_disk_margin, three_axis_margins
    from rocketlin.loops import tvc_loop
    from rocketlin.vehicle import load_vehicle

    v = load_vehicle(ROOT / "vehicles" / "heavy_launcher.toml")
    s = v.slices[0]
    loop = tvc_loop(v, s, axis="all")
    ss = loop.open_loop.with_pade(8)
    w = np.logspace(-1, 2, args.points)
    ctl_sys = ss.to_control()
    (dm, _, _), t_ctl = _best(
        lambda: control.disk_margins(ctl_sys, w, skew=0.0, returnall=True), args.repeat
    )
    r, t_rl = _best(lambda: multiloop_disk_margin(ss, omega=w), args.repeat)
    assert abs(r.alpha - dm.min()) <= 1e-6 * dm.min(), (r.alpha, dm.min())
    print(f"{ss.nstates} states, {args.points} frequencies (Padé 8 loop, same grid):")
    print(f"  python-control disk_margins: {t_ctl * 1e3:8.1f} ms   alpha = {dm.min():.8f}")
    print(f"  rocketlin multiloop:         {t_rl * 1e3:8.1f} ms   alpha = {r.alpha:.8f}")
    r, t = _best(lambda: multiloop_disk_margin(loop.open_loop), args.repeat)
    print(
        f"  rocketlin, exact delays, own grid + refinement: {t * 1e3:.1f} ms, alpha = "
        f"{r.alpha:.8f} at {r.frequency:.4f} rad/s"
    )
    _, t = _best(lambda: three_axis_margins(v, s), 1)
    print(f"  three_axis_margins (whole slice): {t:.2f} s")


if __name__ == "__main__":
    main()
