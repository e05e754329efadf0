"""Audit of the margin classification on a vehicle as committed and on dispersed cases of it.

For every analysed loop it counts, independently of the classifier's own evaluation (the loop's
|L(jω)| is recomputed here by dense LU solves of (jωI − A) x = B, exact delay factor):

* unattributed crossings: crossings without an item, or with an item outside
  {drift, aero, rigid, flex, <mode names>};
* gain-stabilised margins away from a local maximum: |L| at peak·(1 ± h), h = 1e-7 and 1e-5,
  exceeds |L(peak)| (relative 1e-10), or the mode's margin is not −20·log10|L(peak)|;
* passes on missing values: a 'pass' verdict whose value is NaN or −∞;
* unstable loops without an explanation (no unstable pole named).

Also reported: modes without a lobe ('none'), 'n/a' verdicts, unstable loops.

Run:  python benchmarks/classification_audit.py [VEHICLE] [--cases 200] [--axes pitch yaw]

Cases cycle over the vehicle's slices (case i at slice i mod n), drawn from the dispersion
specification beside the vehicle (seed from the specification), judged against the dispersed
criteria. Exit code 1 when any count that must be zero is not.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _dense(loop, w):
    s = loop.system
    A, B, C, D = (np.asarray(m, float) for m in (s.A, s.B, s.C, s.D))
    n = A.shape[0]
    x = 1j * np.asarray(w, float)
    M = x[:, None, None] * np.eye(n) - A
    y = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (x.size, n, 1)))
    return ((C @ y)[:, 0, 0] + D[0, 0]) * np.exp(-x * loop.delay)


def audit(loop, result, counts: Counter, drift: float) -> list[str]:
    """Update ``counts`` for one analysed loop; returns descriptions of violations."""
    bad = []
    rep = result.report
    cl = rep.classified
    names = {m.name for m in cl.modes}
    allowed = {"drift", "aero", "rigid", "flex"} | names
    counts["loops"] += 1
    counts["crossings"] += len(rep.crossings.all)
    if len(cl.categories) != len(rep.crossings.all):
        counts["unattributed"] += abs(len(rep.crossings.all) - len(cl.categories))
        bad.append("crossing count differs from categories")
    for c, k in zip(rep.crossings.all, cl.categories, strict=False):
        if k not in allowed:
            counts["unattributed"] += 1
            bad.append(f"crossing at {c.frequency:.4g} rad/s has item {k!r}")
    for m in cl.modes:
        counts[f"modes_{m.stabilisation}"] += 1
        if m.stabilisation != "gain":
            continue
        wp = m.peak_frequency
        h = np.array([1e-7, 1e-5])
        w = np.concatenate([[wp], wp * (1 - h), wp * (1 + h)])
        mag = np.abs(_dense(loop, w))
        if np.any(mag[1:] > mag[0] * (1 + 1e-10)) or not np.isclose(
            m.margin, -20 * np.log10(mag[0]), atol=1e-8
        ):
            counts["gain_margin_not_at_local_max"] += 1
            bad.append(f"{m.name}: peak at {wp:.6g} rad/s is not a local maximum of |L|")
    for v in rep.verdicts:
        counts[f"verdict_{v.status}"] += 1
        if v.status == "pass" and (np.isnan(v.value) or v.value == -np.inf):
            counts["pass_on_missing"] += 1
            bad.append(f"{v.name} passes with value {v.value}")
    if not rep.stable:
        counts["unstable"] += 1
        if not cl.instability:
            counts["unstable_unexplained"] += 1
            bad.append("unstable loop without a named cause")
    return bad


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("vehicle", nargs="?", default=str(ROOT / "vehicles" / "heavy_launcher.toml"))
    p.add_argument("--cases", type=int, default=200)
    p.add_argument("--axes", nargs="+", default=["pitch", "yaw"])
    args = p.parse_args()
    from rocketlin.analysis.vehicle import DRIFT_FREQUENCY, slice_margins
    from rocketlin.dispersions.apply import dispersed_case
    from rocketlin.dispersions.sampling import case_design
    from rocketlin.dispersions.spec import load_vehicle_with_dispersions
    from rocketlin.loops import tvc_loop

    vehicle, spec = load_vehicle_with_dispersions(args.vehicle)
    t0 = time.perf_counter()
    nominal, dispersed = Counter(), Counter()
    problems: list[str] = []
    for s in vehicle.slices:
        for axis in args.axes:
            r = slice_margins(vehicle, s, axis=axis)
            if r.report is None:
                nominal["errors"] += 1
                continue
            loop = tvc_loop(vehicle, s, axis=axis)
            problems += [f"{s.name} {axis}: {b}" for b in audit(loop, r, nominal, DRIFT_FREQUENCY)]
    t1 = time.perf_counter()
    if spec is not None and args.cases > 0:
        slices = vehicle.slices
        per = -(-args.cases // len(slices))
        designs = [case_design(spec, vehicle, s, cases=per) for s in slices]
        for i in range(args.cases):
            k, j = i % len(slices), i // len(slices)
            v_case, s_case = dispersed_case(vehicle, slices[k], spec, designs[k].draws[j])
            r = slice_margins(v_case, s_case, axis="pitch", dispersed=True)
            if r.report is None:
                dispersed["errors"] += 1
                continue
            loop = tvc_loop(v_case, s_case, axis="pitch")
            problems += [f"case {i} ({slices[k].name}): {b}"
                         for b in audit(loop, r, dispersed, DRIFT_FREQUENCY)]  # fmt: skip
    t2 = time.perf_counter()
    for title, c, dt in (("as committed", nominal, t1 - t0), ("dispersed", dispersed, t2 - t1)):
        print(f"{title}: {c['loops']} loops, {c['crossings']} crossings, {dt:.1f} s")
        for key in ("unattributed", "gain_margin_not_at_local_max", "pass_on_missing",
                    "unstable_unexplained"):  # fmt: skip
            print(f"  {key:32s} {c[key]}")
        extra = {k: v for k, v in sorted(c.items()) if k.startswith(("modes_", "verdict_"))}
        print(f"  unstable loops {c['unstable']}, errors {c['errors']}; {extra}")
    for line in problems[:40]:
        print("  !", line)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
