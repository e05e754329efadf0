"""Audit of the margin classification on a vehicle as committed and on dispersed cases of it.

For every analysed loop it checks the classification against an evaluation of its own: the loop's
L(jω) (or L(e^{jωT}) for an exact sampled loop) is recomputed here by dense LU solves of
(xI − A) y = B with the exact delay factor, independent of the package's modal/Schur evaluation
and of its crossing search. Counted:

* **unattributed crossings**: a crossing without an item or with an item outside
  {drift, aero, rigid, flex, <mode names>}; a crossing of the dense evaluation (log grid of
  ``--grid`` points up to the search limit or the Nyquist frequency, sign changes refined by
  brentq) that the report does not list (*lost*); a listed crossing where the dense |L| ≠ 1
  (gain) or ∠L ≠ −180° (phase) (*not verified*);
* **gain-stabilised margins away from a local maximum**: |L| at peak·(1 ± h), h = 1e-7 and 1e-5,
  exceeds |L(peak)| (relative 1e-10), or the margin is not −20·log10|L(peak)|; also the
  phase-stabilised margins checked against ∠L at their frequency (|distance to −180°| = |margin|);
* **double-counted peaks**: two judged modes reporting the same peak;
* **passes on missing values**: a 'pass' verdict whose value is NaN or −∞;
* unstable loops without an explanation (no unstable pole named).

Also reported: modes without a lobe ('none', of which "shares the lobe of"), 'n/a' verdicts,
unstable loops.

Run:  python benchmarks/classification_audit.py [VEHICLE ...] [--cases 200] [--axes pitch yaw]
      [--exact]    (also the nominal loops in the exact sampled-data model)

Cases cycle over the first vehicle's slices (case i at slice i mod n), drawn from the dispersion
specification beside it (seed from the specification), judged against the dispersed criteria.
Exit code 1 when any count that must be zero is not.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

ROOT = Path(__file__).resolve().parents[1]
MUST_BE_ZERO = ("unattributed", "crossing_lost", "crossing_not_verified",
                "gain_margin_not_at_local_max", "phase_margin_not_at_its_phase",
                "peak_double_counted", "pass_on_missing", "unstable_unexplained")  # fmt: skip


def _dense(loop, w):
    """L at ω (rad/s) by dense solves, delay exact (z^{−k} for a discrete loop)."""
    s = loop.system
    A, B, C, D = (np.asarray(m, float) for m in (s.A, s.B, s.C, s.D))
    n = A.shape[0]
    w = np.atleast_1d(np.asarray(w, float))
    if s.dt is None:
        x = 1j * w
        rot = np.exp(-x * loop.delay)
    else:
        x = np.exp(1j * w * s.dt)
        rot = x ** (-int(round(loop.delay / s.dt)))
    M = x[:, None, None] * np.eye(n) - A
    y = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (x.size, n, 1)))
    return ((C @ y)[:, 0, 0] + D[0, 0]) * rot


def _brute_crossings(loop, lo, hi, floor, npts):
    """(gain crossover ω, phase crossover ω) of the dense evaluation on a log grid [lo, hi]."""
    w = np.geomspace(lo, hi, npts)
    lv = np.concatenate([_dense(loop, w[i : i + 4000]) for i in range(0, w.size, 4000)])
    out = []
    for f, fun, keep in (
        (np.abs(lv) - 1.0, lambda x: abs(_dense(loop, x)[0]) - 1.0, lambda v: True),
        (lv.imag, lambda x: _dense(loop, x)[0].imag,
         lambda v: v.real < 0 and floor <= abs(v) < 1e6),
    ):  # fmt: skip
        roots = []
        for i in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
            if max(abs(lv[i]), abs(lv[i + 1])) > 1e6:  # through a pole, not a crossing
                continue
            r = brentq(fun, w[i], w[i + 1], xtol=1e-14 * w[i + 1], rtol=1e-14)
            if keep(_dense(loop, r)[0]):
                roots.append(r)
        out.append(np.array(roots))
    return out


def _dist(v):
    p = (np.degrees(np.angle(v)) + 180.0) % 360.0
    return np.minimum(p, 360.0 - p)


def audit(loop, result, counts: Counter, drift: float, grid: int) -> list[str]:
    """Update ``counts`` for one analysed loop; returns descriptions of violations."""
    bad = []
    rep = result.report
    cl = rep.classified
    names = {m.name for m in cl.modes}
    allowed = {"drift", "aero", "rigid", "flex"} | names
    counts["loops"] += 1
    allc = rep.crossings.all
    counts["crossings"] += len(allc)
    if len(cl.categories) != len(allc):
        counts["unattributed"] += abs(len(allc) - len(cl.categories))
        bad.append("crossing count differs from categories")
    for c, k in zip(allc, cl.categories, strict=False):
        if k not in allowed:
            counts["unattributed"] += 1
            bad.append(f"crossing at {c.frequency:.4g} rad/s has item {k!r}")
    # --- crossings against the dense evaluation
    dt = loop.system.dt
    top = (
        rep.crossings.omega_max if dt is None else min(rep.crossings.omega_max, 0.9999 * np.pi / dt)
    )
    lo = 1e-3
    wg, wp = _brute_crossings(loop, lo, top, rep.crossings.phase_floor, grid)
    listed = {"gain": np.array([c.frequency for c in rep.crossings.gain]),
              "phase": np.array([c.frequency for c in rep.crossings.phase])}  # fmt: skip
    for kind, ref in (("gain", wg), ("phase", wp)):
        for r in ref:
            if not np.any(np.abs(listed[kind] - r) <= 1e-6 * r):
                counts["crossing_lost"] += 1
                bad.append(f"{kind} crossing of the dense evaluation at {r:.6g} rad/s not listed")
    for c in allc:
        if c.frequency <= 0 or c.frequency < lo:
            continue
        v = _dense(loop, c.frequency)[0]
        # far below 0 dB the dense solve's rounding (≈1e-10 absolute) exceeds the slope of L
        # over ω(1 ± 1e-9): the bracket is then ω(1 ± 1e-6)
        ends = _dense(loop, c.frequency * np.array([1 - 1e-6, 1 + 1e-6]))
        if c.kind == "gain":  # |L| = 1 there, or |L| − 1 changes sign within ω(1 ± 1e-6)
            ok = abs(abs(v) - 1.0) < 1e-6 or np.prod(np.abs(ends) - 1.0) <= 0
        else:  # ∠L = −180° there, or Im L changes sign within ω(1 ± 1e-6) with Re L < 0
            ok = _dist(v) < 1e-5 or (np.prod(ends.imag) <= 0 and v.real < 0)
        if not ok:
            counts["crossing_not_verified"] += 1
            bad.append(f"{c.kind} crossing at {c.frequency:.6g} rad/s: dense L = {v:.6g}")
    # --- modes
    judged = []
    for m in cl.modes:
        counts[f"modes_{m.stabilisation}"] += 1
        if "shares the lobe of" in m.note:
            counts["modes_sharing_a_lobe"] += 1
        if m.stabilisation == "none":
            continue
        judged.append(m)
        wpk = m.peak_frequency
        if m.stabilisation == "gain":
            counts["gain_stabilised"] += 1
            h = np.array([1e-7, 1e-5])
            w = np.concatenate([[wpk], wpk * (1 - h), wpk * (1 + h)])
            mag = np.abs(_dense(loop, w))
            if np.any(mag[1:] > mag[0] * (1 + 1e-10)) or not np.isclose(
                m.margin, -20 * np.log10(mag[0]), atol=1e-8
            ):
                counts["gain_margin_not_at_local_max"] += 1
                bad.append(f"{m.name}: peak at {wpk:.6g} rad/s is not a local maximum of |L|")
        else:
            counts["phase_stabilised"] += 1
            v = _dense(loop, m.margin_frequency)[0]
            if abs(_dist(v) - abs(m.margin)) > 1e-5 or abs(v) < 1 - 1e-6:
                counts["phase_margin_not_at_its_phase"] += 1
                bad.append(f"{m.name}: PM {m.margin:.4g}° but ∠L there is {_dist(v):.4g}° off")
    pk = sorted(m.peak_frequency for m in judged)
    for a, b in zip(pk[:-1], pk[1:], strict=False):
        if b - a <= 1e-6 * b:
            counts["peak_double_counted"] += 1
            bad.append(f"two modes report the peak at {b:.6g} rad/s")
    # --- verdicts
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


def _print(title, c, dt):
    print(f"{title}: {c['loops']} loops, {c['crossings']} crossings, {dt:.1f} s")
    for key in MUST_BE_ZERO:
        print(f"  {key:32s} {c[key]}")
    print(f"  gain-stabilised modes {c['gain_stabilised']}, phase-stabilised {c['phase_stabilised']},"
          f" without a lobe {c['modes_none']} (sharing one: {c['modes_sharing_a_lobe']});"
          f" unstable loops {c['unstable']}, errors {c['errors']}")  # fmt: skip
    extra = {k: v for k, v in sorted(c.items()) if k.startswith("verdict_")}
    print(f"  {extra}")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("vehicles", nargs="*", default=[
        str(ROOT / "vehicles" / "heavy_launcher.toml"),
        str(ROOT / "vehicles" / "heavy_launcher_preliminary.toml")])  # fmt: skip
    p.add_argument("--cases", type=int, default=200)
    p.add_argument("--axes", nargs="+", default=["pitch", "yaw"])
    p.add_argument("--exact", action="store_true", help="also the exact sampled-data loops")
    p.add_argument("--grid", type=int, default=20000, help="dense log-grid points per loop")
    args = p.parse_args()
    from rocketlin.analysis.vehicle import DRIFT_FREQUENCY, slice_margins
    from rocketlin.dispersions.apply import dispersed_case
    from rocketlin.dispersions.sampling import case_design
    from rocketlin.dispersions.spec import load_vehicle_with_dispersions
    from rocketlin.loops import LoopOptions

    problems: list[str] = []
    totals = Counter()
    first = None
    models = [None] + ([LoopOptions(sampling="exact")] if args.exact else [])
    for path in args.vehicles:
        vehicle, spec = load_vehicle_with_dispersions(path)
        first = first or (vehicle, spec)
        for opts in models:
            t0 = time.perf_counter()
            nominal = Counter()
            for s in vehicle.slices:
                for axis in args.axes:
                    r = slice_margins(vehicle, s, axis=axis, options=opts)
                    if r.report is None:
                        nominal["errors"] += 1
                        continue
                    tag = f"{Path(path).name} {s.name} {axis}" + (" exact" if opts else "")
                    problems += [f"{tag}: {b}"
                                 for b in audit(r.loop, r, nominal, DRIFT_FREQUENCY, args.grid)]  # fmt: skip
            _print(f"{Path(path).name} as committed" + (" (exact sampled)" if opts else ""), nominal,
                   time.perf_counter() - t0)  # fmt: skip
            totals.update({k: nominal[k] for k in MUST_BE_ZERO})
    vehicle, spec = first
    if spec is not None and args.cases > 0:
        t1 = time.perf_counter()
        dispersed = Counter()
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
            problems += [f"case {i} ({slices[k].name}): {b}"
                         for b in audit(r.loop, r, dispersed, DRIFT_FREQUENCY, args.grid)]  # fmt: skip
        _print(f"{vehicle.name}: {args.cases} dispersed cases (pitch)", dispersed,
               time.perf_counter() - t1)  # fmt: skip
        totals.update({k: dispersed[k] for k in MUST_BE_ZERO})
    for line in problems[:60]:
        print("  !", line)
    print("must-be-zero totals:", {k: totals[k] for k in MUST_BE_ZERO})
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
