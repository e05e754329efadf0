"""Attitude, drift-minimum and load-relief designs side by side through the same wind and gust.

For a designed vehicle (default: the heavy launcher, whose controller has an accelerometer),
builds the drift-minimum and load-relief variants of its attitude schedule
(:func:`rocketlin.design.time_domain.variant_vehicles`) and, optionally, full designs with
``rocketlin design --variant`` (``--redesign``: the accelerometer gain rule inside the
refinement, slower). Each goes through the LTV simulation of the pitch loop over the first
configuration (lift-off to staging) with a synthetic design wind — a shear profile rising to
``--wind`` m/s at max q̄ and a 1-cosine gust of ``--gust`` m/s over 2 s at max q̄ — and through
the margins engine at every slice and mid-point. Prints the table of peak q̄·α, drift velocity
and displacement, gimbal angle and rate, the lowest rigid crossover and the margin verdict.

    python benchmarks/design_variants.py vehicles/heavy_launcher.toml
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("vehicle", nargs="?", default="vehicles/heavy_launcher.toml")
    ap.add_argument("--wind", type=float, default=30.0, help="steady wind at max q̄, m/s")
    ap.add_argument("--gust", type=float, default=10.0, help="1-cosine gust amplitude, m/s")
    ap.add_argument("--ratio", type=float, default=0.5, help="load relief α/α_w")
    ap.add_argument("--redesign", action="store_true", help="also full variant designs")
    ap.add_argument("--axis", default="pitch")
    ap.add_argument("--window", type=float, nargs=2, default=None, metavar=("T0", "T1"),
                    help="flight-time window, s (default: the first configuration)")  # fmt: skip
    ap.add_argument("--accelerometer-at", default=None, metavar="STATION",
                    help="add an accelerometer at this station when the vehicle has none")  # fmt: skip
    args = ap.parse_args()

    from rocketlin.design import DesignOptions, design_vehicle
    from rocketlin.design.time_domain import compare_variants, variant_vehicles, variants_table
    from rocketlin.simulation import Gust, WindProfile
    from rocketlin.vehicle import load_vehicle
    from rocketlin.vehicle.interpolation import flight_events, slice_interpolator

    t_start = time.perf_counter()
    v = load_vehicle(args.vehicle)
    if args.accelerometer_at and not v.controller.accelerometer:
        from dataclasses import replace

        from rocketlin.vehicle import Sensor

        pos = v.stations[args.accelerometer_at].position
        acc = Sensor(name="accel", kind="accelerometer", station=args.accelerometer_at,
                     position=pos)  # fmt: skip
        v = replace(v, sensors=(*v.sensors, acc),
                    controller=replace(v.controller, accelerometer="accel"))  # fmt: skip
    if args.window:
        t0, t1 = args.window
    else:
        interp = slice_interpolator(v)
        seg = interp.tracks.segments[interp.tracks.segment_of(0)]
        t0, t1 = float(v.times[seg[0]]), float(v.times[seg[1]])
    events = {e.name: e.t for e in flight_events(v, events=("max_qbar",))}
    tq = float(events.get("max_qbar", 0.5 * (t0 + t1)))
    if not t0 + 1.0 <= tq <= t1 - 1.0:
        tq = 0.5 * (t0 + t1)
    wind = WindProfile(
        times=[t0, tq, t1],
        speeds=[0.0, args.wind, 0.3 * args.wind],
        gusts=(Gust(start=tq - 1.0, duration=2.0, amplitude=args.gust),),
    )
    variants = variant_vehicles(v, load_relief_ratio=args.ratio)
    if args.redesign:
        for name, variant in (("drift_minimum", "drift min (designed)"),
                              ("load_relief", "load rel (designed)")):  # fmt: skip
            d = design_vehicle(v, options=DesignOptions(variant=name, load_relief_ratio=args.ratio))
            variants[variant] = d.vehicle
    rows = compare_variants(variants, wind=wind, t_start=t0, t_end=t1, axis=args.axis)
    print(f"{v.name} {args.axis}, t = {t0:g} … {t1:g} s; wind: shear 0 → {args.wind:g} m/s at"
          f" max q̄ (t = {tq:.1f} s) → {0.3 * args.wind:g} m/s, 1-cosine gust {args.gust:g} m/s"
          f" over 2 s at max q̄; load relief α/α_w = {args.ratio:g}")  # fmt: skip
    print(variants_table(rows))
    print(f"({time.perf_counter() - t_start:.0f} s)")


if __name__ == "__main__":
    main()
