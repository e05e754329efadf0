"""Heavy launcher margins with the flight computer at 25 and 50 Hz: half-period model vs exact.

For every slice of ``vehicles/heavy_launcher.toml`` and the pitch axis, the margins of the loop
with the sampler modelled as the hold's average delay T/2 (``sampling='half_period'``, the
default) and as the exact sampled-data loop in z (``sampling='exact'``: ZOH-exact plant with the
20 ms transport delay as whole frames plus a fraction, prewarped-Tustin law), at the file's
50 Hz and at 25 Hz. Prints a Markdown table: stable, rigid PM (deg) at the rigid crossover
(rad/s), rigid GM and aero GM (dB), the worst bending margin (dB for gain-stabilised modes,
deg for phase-stabilised, with its mode; modes folded above Nyquist are marked with their alias
in rad/s) and the time per slice — the rows of the report's sampling comparison
(``rocketlin report --compare-sampling``, :func:`rocketlin.report.sampling.sampling_rows`).

Run:  python benchmarks/sampled_margins.py [--rates 25 50] [--axis pitch]
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from rocketlin.analysis.vehicle import slice_margins
from rocketlin.loops import LoopOptions
from rocketlin.report.sampling import SAMPLING_MODELS, sampling_rows
from rocketlin.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[1]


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
            for model in SAMPLING_MODELS:
                t0 = time.perf_counter()
                r = slice_margins(v, s, axis=args.axis, options=LoopOptions(sampling=model))
                ms = (time.perf_counter() - t0) * 1e3
                (row,) = sampling_rows({model: (r,)}, v.criteria)  # the report's own rows
                if row.stable is None:
                    print(f"| {s.name} | {rate:g} | {model} | error: {row.error[:60]} | | | | | |")
                    continue
                pm = f"{_fmt(row.rigid_pm)} @ {_fmt(row.crossover)}"
                print(f"| {s.name} | {rate:g} | {model} | {row.stable} | {pm} |"
                      f" {_fmt(row.rigid_gm)} | {_fmt(row.aero_gm)} | {row.worst_flex} | {ms:.0f} |")  # fmt: skip


def _fmt(x, spec=".2f"):
    return "—" if x is None else format(x, spec)


if __name__ == "__main__":
    main()
