"""Gain schedules from per-slice designs: building, smoothing (a QP), writing to a vehicle file.

**Schedule.** Per-slice gains g_k at the slice times t_k become a
:class:`~rocketlin.vehicle.model.GainSchedule` against time, interpolated linearly or by PCHIP
(Fritsch & Carlson 1980) exactly as :func:`rocketlin.blocks.gains_at` flies it. Filters are
shared by all slices (the file's one filter list); scheduling filter frequencies is supported by
the blocks layer but not yet by the vehicle file format.

**Smoothing QP.** Scheduled gains that jump from slice to slice excite transients and make the
mid-interval plants harder to cover. :func:`smooth_schedule` solves, per axis and gain,

    minimise   Σ_k ((u_{k+1} − u_k)/(t_{k+1} − t_k) − (u_k − u_{k−1})/(t_k − t_{k−1}))²·w_s
               + Σ_k ((u_k − g_k)/g_k)²
    subject to lo_k ≤ u_k ≤ hi_k,   and optionally u_{k+1} ≥ u_k (or ≤) where monotone,

a convex quadratic program (slope changes, i.e. second divided differences, penalised against
fidelity to the designs; cvxpy, Diamond & Boyd 2016), over the slices of one configuration
(a staging event is a legitimate jump and is not smoothed across). The bounds are each
design's tolerated band; the caller re-verifies the smoothed schedule with the margins engine.

**Writing.** :func:`write_design` rewrites a vehicle TOML file with the designed ``[controller]``
(filters, fixed gains, schedule; everything else kept) and the mode-file paths re-expressed
relative to the new file's folder, so ``rocketlin report`` of the new file shows the design.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Literal

import numpy as np
import tomli_w

from ..errors import ModelError, VehicleDataError
from ..units import DIMENSIONS, unit_system
from ..vehicle.model import AxisGains, ControllerSpec, FilterSpec, GainSchedule, Vehicle
from ..vehicle.schema import GAIN_DIMENSIONS
from .midpoints import same_configuration

__all__ = ["build_schedule", "with_schedule", "smooth_schedule", "write_design", "controller_table"]

_GAINS = ("kp", "kd", "ki", "ka", "kv", "kpos", "kvel")


def _to_file(name: str, value: float, length_m: float) -> float:
    """A gain in SI as written in a file whose length unit is ``length_m`` metres (the gain's
    dimension from the schema: rad per L, L/s or L/s² scale with L; the others do not)."""
    return float(value) * length_m ** -DIMENSIONS[GAIN_DIMENSIONS[name]].length


def build_schedule(
    times: Sequence[float],
    gains: Mapping[str, Sequence[AxisGains]],
    *,
    interpolation: Literal["linear", "pchip"] = "linear",
) -> GainSchedule:
    """A schedule from per-slice gains: ``gains[axis][k]`` at ``times[k]`` (s).

    Gains that are zero at every slice are left out (they keep their fixed value, 0).

    Parameters
    ----------
    times : sequence of float
        Breakpoint times, s, increasing.
    gains : mapping of str to sequence of AxisGains
        Per axis, the gains at each of ``times``.
    interpolation : {'linear', 'pchip'}
        Interpolation between breakpoints.
    """
    t = np.asarray(times, dtype=float)
    table = {}
    for axis, seq in gains.items():
        if len(seq) != t.size:
            raise ModelError(
                f"build_schedule: axis {axis!r} has {len(seq)} gain sets for {t.size} times"
            )
        row = {}
        for name in _GAINS:
            values = np.array([getattr(g, name) for g in seq], dtype=float)
            if name in ("kp", "kd") or np.any(values != 0.0):
                row[name] = values
        table[axis] = row
    return GainSchedule(times=t, gains=table, interpolation=interpolation)


def with_schedule(
    vehicle: Vehicle, schedule: GainSchedule, filters: Sequence[FilterSpec]
) -> Vehicle:
    """The vehicle flying ``schedule`` with ``filters``; designed axes get fixed gains equal to the
    first breakpoint's (gains the schedule leaves out are 0), other axes keep theirs.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    schedule : GainSchedule
        The designed gain schedule.
    filters : sequence of FilterSpec
        The designed filters (replace the controller's).
    """
    ctl: ControllerSpec = vehicle.controller
    axes = dict(ctl.axes)
    for axis, row in schedule.gains.items():
        axes[axis] = AxisGains(**{k: float(v[0]) for k, v in row.items()})
    new = replace(ctl, axes=axes, filters=tuple(filters), schedule=schedule)
    return replace(vehicle, controller=new)


def smooth_schedule(
    times: Sequence[float],
    values: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    *,
    breaks: Sequence[int] = (),
    smoothness: float = 1.0,
    monotone: Literal["increasing", "decreasing"] | None = None,
) -> np.ndarray:
    """Smooth one gain's breakpoint values by the QP of the module docstring.

    Parameters
    ----------
    times : sequence of float, shape (n,)
        Breakpoint times, s.
    values : ndarray, shape (n,)
        Designed values g_k (non-zero).
    lower, upper : ndarray, shape (n,)
        Bounds lo_k ≤ g_k ≤ hi_k.
    breaks : sequence of int
        Indices k where the schedule may jump between k and k + 1 (configuration changes).
    smoothness : float
        Weight w_s of the slope-change penalty (per unit gain·s⁻¹, squared, times the mean
        interval squared so that it is scale-free).
    monotone : {"increasing", "decreasing"} or None

    Returns
    -------
    ndarray, shape (n,)
    """
    import cvxpy as cp

    t = np.asarray(times, dtype=float)
    g = np.asarray(values, dtype=float)
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    n = t.size
    if not (g.shape == lo.shape == hi.shape == (n,)) or np.any(lo > g) or np.any(g > hi):
        raise ModelError(
            "smooth_schedule: values, lower and upper must have shape (n,) with lower ≤ values ≤"
            " upper"
        )
    if np.any(g == 0):
        raise ModelError("smooth_schedule: designed values must be non-zero (relative fidelity)")
    u = cp.Variable(n)
    scale = np.abs(g)
    fidelity = cp.sum_squares(cp.multiply(1.0 / scale, u - g))
    cuts = sorted(set(int(b) for b in breaks))
    segments, start = [], 0
    for b in [*cuts, n - 1]:
        segments.append((start, b))
        start = b + 1
    terms = []
    cons = [u >= lo, u <= hi]
    dt_mean = float(np.mean(np.diff(t))) if n > 1 else 1.0
    for a, b in segments:
        idx = np.arange(a, b + 1)
        if idx.size >= 3:
            h = np.diff(t[idx])
            slopes = [(u[idx[i + 1]] - u[idx[i]]) / h[i] for i in range(idx.size - 1)]
            for i in range(len(slopes) - 1):
                ref = max(scale[idx[i + 1]], 1e-12)
                terms.append((slopes[i + 1] - slopes[i]) * dt_mean / ref)
        if monotone is not None and idx.size >= 2:
            d = u[idx[1:]] - u[idx[:-1]]
            cons.append(d >= 0 if monotone == "increasing" else d <= 0)
    objective = fidelity + (smoothness * cp.sum_squares(cp.hstack(terms)) if terms else 0)
    prob = cp.Problem(cp.Minimize(objective), cons)
    prob.solve(solver=cp.CLARABEL)
    if u.value is None or prob.status not in ("optimal", "optimal_inaccurate"):
        raise ModelError(f"smooth_schedule: the QP is {prob.status}")
    return np.clip(np.asarray(u.value, dtype=float), lo, hi)


def configuration_breaks(vehicle: Vehicle) -> tuple[int, ...]:
    """Indices k where slices k and k + 1 differ in configuration (staging).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle whose consecutive slices are compared.
    """
    return tuple(
        k
        for k in range(len(vehicle.slices) - 1)
        if same_configuration(vehicle.slices[k], vehicle.slices[k + 1]) is not None
    )


def controller_table(vehicle: Vehicle, *, length_m: float = 1.0) -> dict:
    """The ``[controller]`` TOML table of ``vehicle.controller`` (gains in the file's units:
    ka per (L/s²), kv and kvel per (L/s), kpos per L, with L = ``length_m`` metres; everything
    else unit-free or in s, rad/s).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle whose controller is written.
    length_m : float
        The file's length unit L, in m (gains with a length dimension are scaled by it).
    """
    ctl = vehicle.controller
    table: dict = {}
    if ctl.attitude_sensor:
        table["attitude_sensor"] = ctl.attitude_sensor
    if ctl.rate_blend:
        table["rate_blend"] = {k: float(v) for k, v in ctl.rate_blend.items()}
    if ctl.accelerometer:
        table["accelerometer"] = ctl.accelerometer
    if ctl.navigation:
        table["navigation"] = ctl.navigation
    table["delay"] = float(ctl.delay)
    if ctl.sample_rate:
        table["sample_rate"] = float(ctl.sample_rate)
    if ctl.mixing is not None:
        table["mixing"] = np.asarray(ctl.mixing).tolist()
    filters = []
    for f in ctl.filters:
        entry = {"kind": f.kind, "path": f.path}
        if f.name:
            entry["name"] = f.name
        for k, v in f.params.items():
            if isinstance(v, list | tuple | np.ndarray):
                entry[k] = [float(x) for x in v]
            elif isinstance(v, int | np.integer) and not isinstance(v, bool):
                entry[k] = int(v)
            elif isinstance(v, float | np.floating):
                entry[k] = float(v)
            elif isinstance(v, Mapping) and {"times", "values"} <= set(v):
                entry[k] = {  # scheduled against flight time (vehicles/README.md, "Filters")
                    "times": [float(x) for x in v["times"]],
                    "values": [float(x) for x in v["values"]],
                    "interpolation": str(v.get("interpolation", "linear")),
                    "outside": str(v.get("outside", "hold")),
                }
            else:
                raise ModelError(
                    f"filter {f.name or f.kind!r}: parameter {k!r} is neither a number nor a"
                    " table against flight time (times, values); the vehicle file cannot hold it"
                )
        filters.append(entry)
    if filters:
        table["filters"] = filters
    for axis, g in ctl.axes.items():
        row = {"kp": float(g.kp), "kd": float(g.kd)}
        row.update({k: _to_file(k, getattr(g, k), length_m) for k in _GAINS[2:] if getattr(g, k)})
        table[axis] = row
    if ctl.schedule is not None:
        sched = {
            "times": [float(x) for x in ctl.schedule.times],
            "interpolation": ctl.schedule.interpolation,
        }
        for axis, row in ctl.schedule.gains.items():
            sched[axis] = {k: [_to_file(k, x, length_m) for x in v] for k, v in row.items()}
        table["schedule"] = sched
    return table


_NOTE_HEAD = "controller designed by"


def write_design(
    source: str | os.PathLike, vehicle: Vehicle, out: str | os.PathLike, *, note: str = ""
) -> Path:
    """Write ``source`` (a vehicle TOML file) to ``out`` with ``vehicle.controller`` in place of its
    ``[controller]`` table and mode-file paths made valid relative to ``out``'s folder.

    Parameters
    ----------
    source : str or path-like
        The vehicle TOML file the design started from.
    vehicle : Vehicle
        The designed vehicle (its ``controller`` is written).
    out : str or path-like
        The TOML file to write.
    note : str
        Text appended to the written vehicle's description (e.g. how it was designed). A note
        beginning "controller designed by" replaces the part of the description that begins
        so (an earlier design's note) instead of being chained to it.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    VehicleDataError
        ``source`` cannot be read or parsed.
    """
    src = Path(source)
    dst = Path(out)
    try:
        doc = tomllib.loads(src.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise VehicleDataError(f"{src}: cannot read the vehicle file ({exc})") from None
    units = unit_system(doc.get("units", {}).get("system", "SI"))
    doc["controller"] = controller_table(vehicle, length_m=units.length_m)
    base_in, base_out = src.resolve().parent, dst.resolve().parent
    for s in doc.get("slices", []):
        modes = s.get("modes")
        if isinstance(modes, dict) and isinstance(modes.get("file"), str):
            target = (base_in / modes["file"]).resolve()
            modes["file"] = Path(os.path.relpath(target, base_out)).as_posix()
    if note:
        meta = doc.setdefault("metadata", {})
        desc = meta.get("description", "")
        # one design note: a note of an earlier design of the same file is replaced, not chained
        redesign = note.startswith(_NOTE_HEAD)
        kept = [part for part in desc.split(" — ")
                if part and not (redesign and part.startswith(_NOTE_HEAD))]  # fmt: skip
        meta["description"] = " — ".join([*kept, note])
    dst.parent.mkdir(parents=True, exist_ok=True)
    header = f"# Written by rocketlin design from {src.name}.\n"
    dst.write_text(header + tomli_w.dumps(doc), encoding="utf-8")
    return dst
