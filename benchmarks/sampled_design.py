"""Designing against the exact sampled loop vs the half-period (T/2) model, and its cost.

Part 1 (outcome): for each vehicle, rate and slice asked for, the pitch gains kp, kd are designed
by the design layer's own steps (rigid placements, Nelder–Mead start, SLP bandwidth refinement,
the vehicle's filters fixed at the slice) on the channels of each model; each design is then
judged by the margins engine on both models. Prints one Markdown row per (design model, judged
model): pass, binding criterion, rigid PM/GM, worst bending margin.

Part 2 (cost): per slice of the heavy launcher, the time to split the loop into channels and the
time of one surrogate evaluation (:func:`rocketlin.design.grid_margins` with its stability check)
in each model, measured interleaved in one run so that machine load cancels in the ratio.

Run:  python benchmarks/sampled_design.py [--repeat 20]
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

from rocketlin.blocks import filter_at, gains_at
from rocketlin.design import (
    DesignLaw,
    DesignPoint,
    DesignTargets,
    FilterParameters,
    GainStructure,
    check_point,
    grid_margins,
    initial_gains,
    loop_channels,
    placement_candidates,
    refine,
)
from rocketlin.loops import LoopOptions
from rocketlin.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[1]
MODELS = ("half_period", "exact")

# (vehicle file, rate Hz, transport delay s or None = the file's, slice indices)
OUTCOME_CASES = [
    ("quickstart.toml", 21.0, 0.0, (1,)),
    ("quickstart.toml", 25.0, 0.0, (1,)),
    ("quickstart.toml", 50.0, None, (0, 1, 2)),
]


def _design(ch, filters, criteria):
    structure = GainStructure(("kp", "kd"))
    starts = placement_candidates(ch.rigid, DesignTargets())
    x0, _ = initial_gains(ch, filters, structure, criteria, starts)
    res = refine([DesignPoint.at_row(ch, 0)], FilterParameters.fixed(filters), structure,
                 x0[None, :], criteria)  # fmt: skip
    return res.laws[0].gains


def _outcome() -> None:
    print("| vehicle | f_s Hz | slice | designed on | judged on | pass | binding | rigid PM deg |"
          " rigid GM dB | worst bending dB/deg |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, rate, delay, idx in OUTCOME_CASES:
        base = load_vehicle(ROOT / "vehicles" / name)
        kw = {"sample_rate": rate, "sampling": "exact", "discretisation": "tustin"}
        if delay is not None:
            kw["delay"] = delay
        v = dataclasses.replace(base, controller=dataclasses.replace(base.controller, **kw))
        for i in idx:
            s = v.slices[i]
            filters = tuple(filter_at(f, s.t) for f in v.controller.filters)
            for design_model in MODELS:
                ch = loop_channels(v, s, options=LoopOptions(sampling=design_model))
                g = _design(ch, filters, v.criteria)
                ctl = dataclasses.replace(v.controller, axes={**v.controller.axes, "pitch": g},
                                          schedule=None, filters=filters)  # fmt: skip
                flown = dataclasses.replace(v, controller=ctl)
                for judged in MODELS:
                    pc = check_point(flown, s, options=LoopOptions(sampling=judged))
                    c = pc.margins.report.classified
                    bend = [
                        m for m in c.modes if m.name.startswith("bend") and np.isfinite(m.margin)
                    ]
                    worst = min(bend, key=lambda m: m.margin / (6.0 if m.stabilisation == "gain"
                                                                else 30.0), default=None)  # fmt: skip
                    wtext = (f"{worst.name} {worst.margin:.2f} ({worst.stabilisation})"
                             if worst else "—")  # fmt: skip
                    print(f"| {name} | {rate:g} | {s.name} | {design_model} | {judged} |"
                          f" {pc.passed} | {pc.binding} {pc.binding_value:.2f} |"
                          f" {c.rigid_phase_margin_deg:.2f} | {c.rigid_gain_margin_db:.2f} |"
                          f" {wtext} |")  # fmt: skip


def _cost(repeat: int) -> None:
    heavy = load_vehicle(ROOT / "vehicles" / "heavy_launcher.toml")
    print()
    print("| slice | f_s Hz | channels ms T/2 | channels ms exact | surrogate ms T/2 |"
          " surrogate ms exact | states T/2 / exact |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for rate in (25.0, 50.0):
        v = dataclasses.replace(heavy, controller=dataclasses.replace(heavy.controller,
                                                                      sample_rate=rate))  # fmt: skip
        for s in v.slices:
            split, evals, states = {m: [] for m in MODELS}, {m: [] for m in MODELS}, {}
            law = DesignLaw(gains_at(v.controller, "pitch", t=s.t, outside="hold"),
                            v.controller.filters)  # fmt: skip
            chans = {}
            for _ in range(2):
                for m in MODELS:
                    t0 = time.perf_counter()
                    chans[m] = loop_channels(v, s, options=LoopOptions(sampling=m))
                    split[m].append(time.perf_counter() - t0)
            for _ in range(repeat):
                for m in MODELS:
                    t0 = time.perf_counter()
                    grid_margins(chans[m], law, v.criteria)
                    evals[m].append(time.perf_counter() - t0)
            states = {m: chans[m].nstates for m in MODELS}
            print(f"| {s.name} | {rate:g} | {1e3 * min(split['half_period']):.0f} |"
                  f" {1e3 * min(split['exact']):.0f} | {1e3 * np.median(evals['half_period']):.1f} |"
                  f" {1e3 * np.median(evals['exact']):.1f} |"
                  f" {states['half_period']} / {states['exact']} |")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=20, help="surrogate evaluations per model")
    ap.add_argument("--skip-outcome", action="store_true")
    args = ap.parse_args()
    if not args.skip_outcome:
        _outcome()
    _cost(args.repeat)


if __name__ == "__main__":
    main()
