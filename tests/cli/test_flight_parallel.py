"""The command line's flight-wide margins, one axis per process, are the serial call's result."""

from __future__ import annotations

import json
from pathlib import Path

from rocketlin.analysis import flight_margins
from rocketlin.cli._flight import FlightRun
from rocketlin.report.flight import flight_json
from rocketlin.vehicle import load_vehicle

ROOT = Path(__file__).resolve().parents[2]


def test_axes_in_parallel_processes_give_the_serial_result_value_for_value():
    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    serial = flight_margins(v, step=10.0, axes=("pitch", "yaw"))
    calls = []
    parallel = FlightRun(v, ("pitch", "yaw"), 10.0).result(progress=lambda: calls.append(1))
    assert parallel == serial  # every field, every array element
    assert [(p.t, p.axis) for p in parallel.points] == [(p.t, p.axis) for p in serial.points]
    assert json.loads(flight_json(parallel)) == json.loads(flight_json(serial))
    assert len(calls) == len(serial.points)  # progress counts every (time, axis)
    assert parallel.worst == serial.worst and parallel.failure_lines() == serial.failure_lines()


def test_reused_slice_results_and_the_serial_switch_give_the_same():
    from rocketlin import vehicle_margins

    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    results = vehicle_margins(v)
    serial = flight_margins(v, step=20.0, axes=("pitch", "yaw"), results=results)
    assert FlightRun(v, ("pitch", "yaw"), 20.0, results=results).result() == serial
    assert FlightRun(v, ("pitch", "yaw"), 20.0, results=results, parallel=False).result() == serial
    one = FlightRun(v, ("yaw",), 20.0).result()
    assert one == flight_margins(v, step=20.0, axes=("yaw",))
