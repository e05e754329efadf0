"""The flight-wide margins of the command line, one axis per process.

:func:`rocketlin.analysis.flight_margins` analyses every (time, axis) of the flight grid one after
another; the axes are independent (each point is :func:`~rocketlin.analysis.vehicle.slice_margins`
of the interpolated slice at that time), so :class:`FlightRun` analyses the first axis in this
process and each other axis in a child process forked for it, started at once (the caller goes
on, e.g. submitting the report's charts, and collects the result with :meth:`FlightRun.result`).
The points are put back in the order of the serial run (time, then axis), so the result is the
:class:`~rocketlin.analysis.FlightMargins` the serial call returns, value for value (a test
checks it). A child that fails or dies costs nothing but time: its axis is analysed here.
Without ``fork`` (Windows, macOS' default), with one core or one axis, everything runs here.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from dataclasses import replace

from .._processes import available_cores, can_fork

__all__ = ["FlightRun"]


def _child(conn, vehicle, step: float, axis: str, results) -> None:
    from ..analysis.flight import flight_margins

    try:
        fm = flight_margins(vehicle, step=step, axes=(axis,), results=results)
        conn.send(("ok", fm))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which redoes the axis
        try:
            conn.send(("error", repr(exc)))
        except Exception:  # noqa: BLE001 - a result that cannot be sent: the parent redoes it
            pass
    finally:
        conn.close()


class FlightRun:
    """Flight-wide margins of ``axes`` being computed (module docstring).

    Parameters
    ----------
    vehicle : Vehicle
    axes : sequence of str
    step : float
        Grid step, s.
    results : sequence of SliceMargins
        The delivered slices' margins (reused, as :func:`flight_margins` does).
    parallel : bool
        False: everything in this process, one axis after another (the serial call itself).
    """

    def __init__(self, vehicle, axes: Sequence[str], step: float, *, results=(),
                 parallel: bool = True) -> None:  # fmt: skip
        self.vehicle, self.axes, self.step = vehicle, tuple(axes), float(step)
        self.results = tuple(results)
        self._children: list[tuple[str, object, object]] = []
        if parallel and can_fork() and len(self.axes) > 1 and available_cores() > 1:
            ctx = multiprocessing.get_context("fork")
            for axis in self.axes[1:]:
                parent, child = ctx.Pipe(duplex=False)
                mine = tuple(r for r in self.results if r.axis == axis)
                p = ctx.Process(target=_child, args=(child, vehicle, self.step, axis, mine),
                                daemon=True)  # fmt: skip
                p.start()
                child.close()  # the child's end lives in the child only: EOF when it dies
                self._children.append((axis, p, parent))

    def result(self, progress: Callable[[], None] | None = None):
        """The :class:`~rocketlin.analysis.FlightMargins` of every axis, as the serial call
        ``flight_margins(vehicle, step=step, axes=axes, results=results)`` gives it.

        ``progress`` is called once per (time, axis) analysed in this process (the other axes'
        points count when their process returns).
        """
        from ..analysis.flight import flight_margins

        if not self._children:
            return flight_margins(self.vehicle, step=self.step, axes=self.axes,
                                  progress=progress, results=self.results)  # fmt: skip
        first = self.axes[0]
        parts = {first: flight_margins(self.vehicle, step=self.step, axes=(first,),
                                       progress=progress,
                                       results=[r for r in self.results if r.axis == first])}  # fmt: skip
        for axis, proc, conn in self._children:
            try:
                status, value = conn.recv()
            except (EOFError, OSError):
                status, value = "died", None
            conn.close()
            proc.join()
            if status != "ok":
                value = flight_margins(self.vehicle, step=self.step, axes=(axis,),
                                       results=[r for r in self.results if r.axis == axis])  # fmt: skip
            parts[axis] = value
            if progress is not None:
                for _ in value.points:
                    progress()
        self._children = []
        return _merge(parts, self.axes)


def _merge(parts: dict, axes: tuple[str, ...]):
    """One FlightMargins from one per axis: the points in the serial order (time, then axis)."""
    base = parts[axes[0]]
    by_axis = {a: list(parts[a].points) for a in axes}
    n = len(by_axis[axes[0]])
    if any(len(p) != n for p in by_axis.values()):
        raise RuntimeError("flight margins per axis: the axes' time grids differ")
    points = []
    for k in range(n):
        t = by_axis[axes[0]][k].t
        for a in axes:
            p = by_axis[a][k]
            if p.t != t:
                raise RuntimeError("flight margins per axis: the axes' time grids differ")
            points.append(p)
    return replace(base, axes=axes, points=tuple(points))
