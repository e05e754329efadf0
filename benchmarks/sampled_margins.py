"""Heavy launcher margins with the flight computer at 25 and 50 Hz: half-period model vs exact.

For every slice of ``vehicles/heavy_launcher.toml`` and the pitch axis, the margins of the loop
with the sampler modelled as the hold's average delay T/2 (``sampling='half_period'``, the
default) and as the exact sampled-data loop in z (``sampling='exact'``: ZOH-exact plant with the
20 ms transport delay as whole frames plus a fraction, prewarped-Tustin law), at the file's
50 Hz and at 25 Hz. Prints a Markdown table: stable, rigid PM (deg) at the rigid crossover
(rad/s), rigid GM and aero GM (dB), the worst bending margin (dB for gain-stabilised modes,
deg for phase-stabilised, with its mode; modes folded above Nyquist are marked with their alias
in rad/s) and the time per slice.

Run:  python benchmarks/sampled_margins.py [--rates 25 50] [--axis pitch]
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from rocketlin.analysis.vehicle import slice_margins
from rocketlin.loops import LoopOptions
from rocketlin.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[1]


def _fmt(x, spec=".2f"):
    return "—" if x is None else format(x, spec)


def _worst_bending(res):
    c = res.report.classified
    alias = {name: a for name, _, a in res.aliases}
    rows = []
    for m in c.modes:
        if m.kind != "bending":
            continue
        # gain margin in dB, phase margin in deg: rank by the criterion's shortfall ratio
        need = 6.0 if m.stabilisation == "gain" else 30.0
        rows.append((m.margin / need, m))
    if not rows:
        return "—"
    _, m = min(rows, key=lambda r: r[0])
    unit = "dB" if m.stabilisation == "gain" else "°"
    tag = f" (alias {alias[m.name]:.1f})" if m.name in alias else ""
    return f"{m.name} {m.margin:.2f} {unit}{tag}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rates", type=float, nargs="+", default=[25.0, 50.0])
    ap.add_argument("--axis", default="pitch")
    args = ap.parse_args()
    base = load_vehicle(ROOT / "vehicles" / "heavy_launcher.toml")
    print("| slice | f_s Hz | model | stable | rigid PM deg @ rad/s | rigid GM dB | aero GM dB |"
          " worst bending | ms |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    for s in base.slices:
        for rate in args.rates:
            ctl = dataclasses.replace(base.controller, sample_rate=rate)
            v = dataclasses.replace(base, controller=ctl)
            for model in ("half_period", "exact"):
                t0 = time.perf_counter()
                r = slice_margins(v, s, axis=args.axis, options=LoopOptions(sampling=model))
                ms = (time.perf_counter() - t0) * 1e3
                if r.report is None:
                    print(f"| {s.name} | {rate:g} | {model} | error: {r.error[:60]} | | | | | |")
                    continue
                c = r.report.classified
                x = c.rigid_crossover
                pm = f"{_fmt(c.rigid_phase_margin_deg)} @ {_fmt(x.frequency if x else None)}"
                print(f"| {s.name} | {rate:g} | {model} | {r.report.stable} | {pm} |"
                      f" {_fmt(c.rigid_gain_margin_db)} | {_fmt(c.aero_gain_margin_db)} |"
                      f" {_worst_bending(r)} | {ms:.0f} |")  # fmt: skip


if __name__ == "__main__":
    main()
