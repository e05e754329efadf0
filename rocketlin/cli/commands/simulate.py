"""``rocketlin simulate VEHICLE``: time-domain simulation of the scheduled loop over a window.

Simulates the scheduled TVC loop of one axis between two flight times (plant and gains
interpolated between slices along tracked modes, actuator rate and position limits as
nonlinearities) driven by a wind file (steady profile with shear plus 1-cosine gusts; TOML, see
:mod:`rocketlin.simulation.wind`) or, without one, by a 10 m/s, 2 s gust at max q̄ (or mid-window).
Writes ``simulation.png``, ``simulation.json`` and ``index.html`` to ``--out`` and, with
``--injection``, checks the time-domain gain and delay margins at the slices in the window
against the frequency-domain ones. Exit code 0 when the response stays bounded (and every
injection check agrees), 1 when it diverges, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
import warnings

from ...axes import PLANAR_AXES
from .._common import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK

_DEG = 57.29577951308232


def register(sub) -> None:
    """Add the ``simulate`` sub-command."""
    p = sub.add_parser(
        "simulate",
        help="time-domain simulation of the scheduled loop over a flight-time window",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    p.add_argument("vehicle", help="vehicle TOML file")
    p.add_argument(
        "--from", dest="t_start", type=float, help="start time, s (default: first slice)"
    )
    p.add_argument(
        "--to",
        dest="t_end",
        type=float,
        help="end time, s (default: last slice of the same configuration)",
    )
    p.add_argument("--wind", help="wind file (TOML, SI): [profile] times/speed, [[gusts]]")
    p.add_argument("--axis", default="pitch", choices=PLANAR_AXES, help="loop (default pitch)")
    p.add_argument(
        "-o", "--out", help="output folder (default reports/<vehicle>/simulation-<axis>)"
    )
    p.add_argument(
        "--dt", type=float, default=1e-3, help="largest integration step, s (default 1 ms)"
    )
    p.add_argument("--modes", type=int, help="keep at most this many bending modes (lowest first)")
    p.add_argument("--no-limits", action="store_true", help="ignore actuator rate/position limits")
    p.add_argument(
        "--injection",
        action="store_true",
        help="check time-domain gain/delay margins at the slices in the window",
    )
    p.add_argument("--no-plots", action="store_true", help="write no files, print the summary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Simulate and write the outputs; errors propagate as RocketlinError (exit 2)."""
    from pathlib import Path

    from ...loops import LoopOptions
    from ...plant import PlantOptions
    from ...simulation import InjectionOptions, SimulationOptions, injection_margins, simulate
    from ...vehicle import load_vehicle

    err = sys.stderr
    vehicle = load_vehicle(args.vehicle)
    if args.modes is not None and args.modes < 0:
        err.write("rocketlin: error: --modes must be ≥ 0\n")
        return EXIT_BAD_INPUT
    interp, t0, t1, wind, wind_note = simulation_window(
        vehicle, t_start=args.t_start, t_end=args.t_end, wind_file=args.wind
    )
    loop = LoopOptions(plant=PlantOptions(n_modes=args.modes))
    options = SimulationOptions(loop=loop, dt=args.dt, limits=not args.no_limits)
    result = simulate(
        vehicle,
        t_start=t0,
        t_end=t1,
        axis=args.axis,
        wind=wind,
        options=options,
        interpolator=interp,
    )
    out = sys.stdout
    axis = args.axis
    out.write(
        f"{vehicle.name} {axis}: t = {t0:g} … {t1:g} s, {wind_note}\n"
        f"  delay {result.delay * 1e3:.1f} ms, step {result.dt * 1e3:.3g} ms, "
        f"{len(result.knots)} model knots\n"
        f"  peak attitude error {_DEG * result.peak(f'{axis}.attitude_error'):.3f} deg, "
        f"gimbal {_DEG * result.peak(f'tvc.{axis}.delta'):.3f} deg, "
        f"rate {_DEG * result.peak(f'tvc.{axis}.delta_dot'):.3f} deg/s, "
        f"q̄·α {_DEG / 1000 * result.peak(f'{axis}.qbar_alpha'):.2f} kPa·deg\n"
        f"  on rate limit {100 * result.rate_limited:.1f} % of the time, "
        f"on position limit {100 * result.position_limited:.1f} %\n"
    )
    for note in result.notes:
        out.write(f"  note: {note}\n")
    injections = []
    if args.injection:
        opts = InjectionOptions(loop=loop, dt=args.dt, gain_step_db=2.0, delay_step=0.02, refine=2)
        for s in vehicle.slices:
            if t0 - 1e-9 <= s.t <= t1 + 1e-9:
                m = injection_margins(vehicle, s, axis=axis, options=opts)
                injections.append(m)
                out.write(
                    f"  injection at {s.name} (t = {s.t:g} s): "
                    f"{'agrees' if m.agrees else 'DISAGREES'} with the frequency domain\n"
                )
                for b in m.brackets:
                    scale, unit = (1000.0, "ms") if b.kind == "delay" else (1.0, "dB")
                    out.write(
                        f"    {b.kind:15s} time [{scale * b.stable:.3g}, "
                        f"{scale * b.diverged:.3g}] {unit}  frequency "
                        f"{scale * b.frequency_domain:.4g} {unit}\n"
                    )
    if not args.no_plots:
        from ...report.simulation import write_simulation

        folder = Path(args.out or Path("reports") / vehicle.name / f"simulation-{axis}")
        files = write_simulation(result, folder, injection=injections)
        out.write("wrote " + ", ".join(str(f) for f in files) + "\n")
    status = f"DIVERGED at t = {result.diverged_at:g} s" if result.diverged else "bounded"
    out.write(f"{status}\n")
    ok = not result.diverged and all(m.agrees for m in injections)
    return EXIT_OK if ok else EXIT_CRITERIA


def simulation_window(vehicle, *, t_start=None, t_end=None, wind_file=None):
    """Interpolator, window (t0, t1), wind and a note on it.

    Defaults: from the first slice to the last slice of the same configuration (tracked-mode
    segment), and a 10 m/s, 2 s 1-cosine gust at max q̄ (or mid-window).

    Raises
    ------
    SelectionError
        An empty or reversed window (``--to`` not after ``--from``).
    """
    from ...simulation import Gust, WindProfile, load_wind
    from ...vehicle.interpolation import flight_events, slice_interpolator

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        interp = slice_interpolator(vehicle)
    for w in caught:
        sys.stderr.write(f"warning: {w.message}\n")
    times = vehicle.times
    t0 = float(times[0]) if t_start is None else t_start
    if t_end is None:
        k = max(int(sum(times <= t0 + 1e-9)) - 1, 0)
        seg = interp.tracks.segments[interp.tracks.segment_of(k)]
        t1 = float(times[seg[1]])
    else:
        t1 = t_end
    if not t1 > t0:
        from ...errors import SelectionError

        raise SelectionError(f"need --to > --from; got {t0:g} … {t1:g} s")
    if wind_file:
        return interp, t0, t1, load_wind(wind_file), f"wind file {wind_file}"
    events = {e.name: e.t for e in flight_events(vehicle, events=("max_qbar",))}
    t_gust = events.get("max_qbar", 0.5 * (t0 + t1))
    if not t0 <= t_gust - 1.0 <= t_gust + 1.0 <= t1:
        t_gust = 0.5 * (t0 + t1)
    wind = WindProfile(gusts=(Gust(start=t_gust - 1.0, duration=2.0, amplitude=10.0),))
    return (
        interp,
        t0,
        t1,
        wind,
        f"default 1-cosine gust 10 m/s over 2 s centred at t = {t_gust:g} s",
    )
