"""Run a dispersion study: validate, design, evaluate in batches on an executor, store, collect.

:func:`run_dispersions` does, in order:

1. resolve the slices and axes and **validate the specification against the vehicle** at those
   slices (:meth:`~rocketlin.dispersions.spec.DispersionSpec.check`), before any case runs;
   flight times between the delivered slices (``times=``) are dispersed at the slice that the
   vehicle layer's one interpolation rule gives there
   (:class:`~rocketlin.vehicle.interpolation.SliceInterpolator`: tracked modes, degenerate
   pairs as subspaces, trajectory and mass data linear in time), so a dispersed case between
   slices is the interpolated nominal slice with the case's draws applied — the same drawn
   values, for ``random`` sampling, as at the delivered slices (one dispersed vehicle along the
   flight);
2. compute each slice's design (:func:`~rocketlin.dispersions.sampling.case_design`);
3. open the output folder, if any, and skip the cases it already holds (resume);
4. split the remaining cases of every (slice, axis) into batches and run them on the executor
   (:mod:`rocketlin.dispersions.executors`), writing each batch as it finishes
   (:mod:`rocketlin.dispersions.store`) and reporting progress;
5. assemble the results of cases 0 … n−1 (:mod:`rocketlin.dispersions.results`), with the
   nominal vehicle beside them as case −1.

The split into batches only schedules work: every case is computed from its own draws, so the
results are equal for any ``batch_size``, executor and number of workers.
"""

from __future__ import annotations

import hashlib
import math
import pickle
import time
import warnings
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import numpy as np

from .. import __version__
from ..axes import PLANAR_AXES
from ..errors import RocketlinError
from ..loops import LoopOptions
from ..vehicle.interpolation import SliceInterpolator, slice_interpolator
from ..vehicle.model import TimeSlice, Vehicle
from ..vehicle.tracking import ModeTrackingWarning
from ._errors import DispersionSpecError, DispersionStoreError
from ._portable import Portable, pack
from .engine import NicholsGrid, SliceTask, run_batch
from .executors import Executor, ProcessExecutor, SerialExecutor
from .results import DispersionResults, slice_from_records
from .sampling import case_design
from .spec import DispersionSpec, spec_from_dict
from .store import RunStore, entry_key

__all__ = [
    "run_dispersions",
    "load_results",
    "load_worst_cases",
    "save_worst_cases",
    "vehicle_fingerprint",
    "resolve_slices",
    "dispersion_slices",
]

_AXES = PLANAR_AXES
_MAX_BATCH = 50


def vehicle_fingerprint(vehicle: Vehicle) -> str:
    """SHA-256 of the vehicle's content (every field, arrays by value)."""
    return hashlib.sha256(pickle.dumps(pack(vehicle), protocol=4)).hexdigest()


def resolve_slices(
    vehicle: Vehicle, slices: Iterable[str | int | TimeSlice] | str | None
) -> tuple[int, ...]:
    """Indices into ``vehicle.slices`` of slices given by label/name, index or object.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle.
    slices : iterable of (str, int or TimeSlice), a single one, or None
        Slices by label or ``t=…s`` name, index (negative from the end) or object; None:
        all.

    Returns
    -------
    tuple of int
        Indices into ``vehicle.slices``.
    """
    if slices is None:
        return tuple(range(len(vehicle.slices)))
    if isinstance(slices, str | int | TimeSlice):
        slices = [slices]
    out = []
    for s in slices:
        if isinstance(s, TimeSlice):
            hit = [i for i, t in enumerate(vehicle.slices) if t is s or t == s]
        elif isinstance(s, int) and not isinstance(s, bool):
            hit = [s] if -len(vehicle.slices) <= s < len(vehicle.slices) else []
            hit = [h % len(vehicle.slices) for h in hit]
        else:
            hit = [i for i, t in enumerate(vehicle.slices) if s in (t.label, t.name)]
        if not hit:
            names = [t.name for t in vehicle.slices]
            raise DispersionSpecError(f"vehicle {vehicle.name!r}: no slice {s!r}; have {names}")
        if hit[0] not in out:
            out.append(hit[0])
    return tuple(out)


def dispersion_slices(
    vehicle: Vehicle,
    slices: Iterable[str | int | TimeSlice] | str | None = None,
    times: Iterable[float] | None = None,
    *,
    interpolator: SliceInterpolator | None = None,
) -> tuple[tuple[TimeSlice, int, tuple[str, ...]], ...]:
    """The nominal slices a dispersion study runs at, in flight order.

    Parameters
    ----------
    vehicle : Vehicle
    slices : label(s), index(es) or TimeSlice(s), optional
        Delivered slices (:func:`resolve_slices`). Default: every slice when ``times`` is None,
        none otherwise.
    times : iterable of float, optional
        Flight times, s. A time of a delivered slice is that slice; any other time inside the
        slice span is the slice the one interpolation rule gives there
        (:meth:`~rocketlin.vehicle.interpolation.SliceInterpolator.at`), named ``'t=<t>s'``.
    interpolator : SliceInterpolator, optional
        Interpolation with tracks made elsewhere (default: :func:`slice_interpolator` of
        ``vehicle``, unmatched modes kept and flagged).

    Returns
    -------
    tuple of (TimeSlice, int, tuple of str)
        Per slice: the nominal slice, its index in ``vehicle.slices`` (−1 when interpolated)
        and the interpolation's flags (unmatched modes kept from the nearer delivery).

    Raises
    ------
    DispersionSpecError
        An unknown slice, a time that is not a finite number, outside the slice span or across
        a configuration change (staging), naming the time and the slices around it.
    """
    chosen = {}
    if slices is not None or times is None:
        for i in resolve_slices(vehicle, slices):
            chosen[round(float(vehicle.slices[i].t), 9)] = (vehicle.slices[i], i, ())
    if times is not None:
        interp = interpolator
        for t in times:
            try:
                t = float(t)
            except (TypeError, ValueError):
                t = float("nan")
            if not np.isfinite(t):
                raise DispersionSpecError(
                    f"vehicle {vehicle.name!r}: dispersion times must be flight times in s; "
                    f"got {t!r}"
                )
            hit = np.flatnonzero(np.abs(vehicle.times - t) <= 1e-9)
            if hit.size:
                i = int(hit[0])
                chosen[round(float(vehicle.slices[i].t), 9)] = (vehicle.slices[i], i, ())
                continue
            if interp is None:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", ModeTrackingWarning)  # flagged per slice
                    interp = slice_interpolator(vehicle)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", ModeTrackingWarning)
                    ts = interp.at(t)
                notes = interp.notes(t)
            except RocketlinError as exc:
                raise DispersionSpecError(f"dispersion time t = {t:g} s: {exc}") from None
            chosen[round(t, 9)] = (ts, -1, tuple(notes))
    return tuple(chosen[k] for k in sorted(chosen))


def _identity_row(spec: DispersionSpec, columns) -> np.ndarray:
    return np.array(
        [1.0 if spec.parameters[c.parameter].apply == "scale" else 0.0 for c in columns]
    )


def run_dispersions(
    vehicle: Vehicle,
    spec: DispersionSpec,
    *,
    cases: int | None = None,
    slices: Iterable[str | int | TimeSlice] | str | None = None,
    times: Iterable[float] | None = None,
    axes: Sequence[str] = ("pitch",),
    executor: Executor | None = None,
    batch_size: int | None = None,
    out: str | Path | None = None,
    resume: bool = True,
    loop_options: LoopOptions | None = None,
    nichols: NicholsGrid | None = None,
    progress: Callable[[int, int], None] | None = None,
    interpolator: SliceInterpolator | None = None,
) -> DispersionResults:
    """Margins of dispersed cases of a vehicle, slice by slice and axis by axis.

    Parameters
    ----------
    vehicle : Vehicle
        The nominal vehicle.
    spec : DispersionSpec
        What varies and how cases are sampled (:mod:`rocketlin.dispersions.spec`).
    cases : int, optional
        Number of cases per (slice, axis) (default ``spec.cases``; corners: 2^k).
    slices : label(s), index(es) or TimeSlice(s), optional
        Delivered slices. Default: every slice when ``times`` is None, none otherwise.
    times : iterable of float, optional
        Flight times (s) to disperse at, between or at the delivered slices: the nominal slice
        there is the one interpolation rule's (:func:`dispersion_slices`), flagged in the
        results when it kept an unmatched mode (``SliceDispersion.interpolated``, ``notes``).
    axes : sequence of {"pitch", "yaw"}
    executor : Executor, optional
        Default: :class:`ProcessExecutor` on all cores.
    batch_size : int, optional
        Cases per task (default: about four tasks per worker, at most 50). Results do not
        depend on it.
    out : path, optional
        Output folder for incremental results (resumable); None keeps everything in memory.
    resume : bool
        With ``out``: keep the cases already there (True) or start afresh (False).
    loop_options : LoopOptions, optional
        Loop and plant options (e.g. ``PlantOptions(n_modes=…)``).
    nichols : NicholsGrid, optional
        Grid of the stored open-loop responses (``NicholsGrid(enabled=False)`` stores none).
    progress : callable(done, total), optional
        Called after each finished batch with the cases done so far and the cases to do.
    interpolator : SliceInterpolator, optional
        Interpolation for ``times`` with tracks made elsewhere (default: made here).

    Returns
    -------
    DispersionResults

    Raises
    ------
    DispersionSpecError
        A specification that does not fit the vehicle (before any case runs).
    DispersionStoreError
        ``out`` holds a different run.
    """
    t0 = time.perf_counter()
    if not isinstance(spec, DispersionSpec):
        raise DispersionSpecError(f"spec must be a DispersionSpec; got {type(spec).__name__}")
    bad = [a for a in axes if a not in _AXES]
    if bad or not axes:
        raise DispersionSpecError(f"axes must be a non-empty subset of {_AXES}; got {list(axes)}")
    if cases is not None and not (isinstance(cases, int) and cases >= 1):
        raise DispersionSpecError(f"cases must be an integer ≥ 1; got {cases!r}")
    if batch_size is not None and not (isinstance(batch_size, int) and batch_size >= 1):
        raise DispersionSpecError(f"batch_size must be an integer ≥ 1; got {batch_size!r}")
    chosen = dispersion_slices(vehicle, slices, times, interpolator=interpolator)
    spec.check(vehicle, [ts for ts, _, _ in chosen])
    executor = executor or ProcessExecutor()
    nichols = nichols or NicholsGrid()
    n = spec.case_count(cases)
    designs = [case_design(spec, vehicle, ts, cases=n) for ts, _, _ in chosen]

    store = (
        None if out is None else _open_store(out, vehicle, spec, n, loop_options, nichols, resume)
    )

    entries, payloads, batches, records, responses = {}, {}, [], {}, {}
    todo_total = 0
    for (ts, i, notes), design in zip(chosen, designs, strict=True):
        for axis in axes:
            key = entry_key(ts.name, axis)
            entries[key] = {
                "vehicle": vehicle.name,
                "slice": ts.name,
                "t": ts.t,
                "axis": axis,
                "sampling": spec.sampling,
                "seed": spec.seed,
                "columns": list(design.column_names),
                "file": f"{key}.jsonl",
            }
            if i < 0:
                entries[key].update(interpolated=True, notes=list(notes))
            task = SliceTask(
                vehicle=vehicle, slice_index=i, axis=axis, spec=spec,
                loop_options=loop_options, nichols=nichols, slice=None if i >= 0 else ts,
            )  # fmt: skip
            done = {}
            if store is not None:
                store.add_entry(key, entries[key])
                done = store.records(key)
            records[key] = done
            responses[key] = {}
            todo = [c for c in range(-1, n) if c not in done]
            if -1 in todo:  # the nominal vehicle, computed here
                todo.remove(-1)
                nominal = run_batch(
                    Portable(task), [-1], _identity_row(spec, design.columns)[None, :]
                )
                records[key][-1] = nominal.records[0]
                responses[key].update(nominal.nichols)
                if store is not None:
                    store.append(key, nominal)
            if todo:
                payloads[key] = Portable(task)
                todo_total += len(todo)
                batches.append((key, np.array(todo), design))
    size = batch_size or _default_batch(todo_total, executor)
    split = []
    for key, todo, design in batches:
        for lo in range(0, todo.size, size):
            chunk = todo[lo : lo + size]
            split.append((key, chunk, np.asarray(design.draws[chunk])))
    done_count = 0
    if progress is not None:
        progress(0, todo_total)
    for key, result in executor.map_batches(run_batch, payloads, split):
        for r in result.records:
            records[key][r["case"]] = r
        if store is None:
            responses[key].update(result.nichols)
        else:
            store.append(key, result)
        done_count += len(result.records)
        if progress is not None:
            progress(done_count, todo_total)

    out_slices = []
    for key, entry in entries.items():
        recs = [records[key][c] for c in range(-1, n)]
        if store is not None:
            resp = store.nichols(key, set(range(-1, n))) if nichols.enabled else None
        else:
            resp = responses[key] if nichols.enabled else None
        out_slices.append(slice_from_records(entry, recs, nichols=resp))
    return DispersionResults(
        vehicle=vehicle.name,
        slices=tuple(out_slices),
        spec=spec,
        n_cases=n,
        out=None if out is None else str(out),
        elapsed_s=time.perf_counter() - t0,
    )


def _open_store(out, vehicle, spec, n, loop_options, nichols, resume) -> RunStore:
    identity = {
        "vehicle": vehicle_fingerprint(vehicle),
        "spec": spec.fingerprint(),
        "sampling": spec.sampling,
        "seed": spec.seed,
        "n_cases": None if spec.sampling == "random" else n,  # random cases do not depend on n
        "loop_options": repr(loop_options),
        "nichols": repr(nichols),
    }
    header = {
        "rocketlin": __version__,
        "vehicle": vehicle.name,
        "vehicle_source": vehicle.source,
        "spec": spec.to_dict(),
        "spec_source": spec.source,
        "n_cases": n,
    }
    return RunStore.open(out, identity=identity, header=header, resume=resume)


def _default_batch(total: int, executor: Executor) -> int:
    workers = executor.workers or 4
    if isinstance(executor, SerialExecutor):
        return _MAX_BATCH
    return max(1, min(_MAX_BATCH, math.ceil(total / (4 * workers))))


def load_results(out: str | Path, *, nichols: bool = True) -> DispersionResults:
    """The results stored in an output folder (the finished cases, also of an interrupted run).

    Parameters
    ----------
    out : str or Path
        The run's output folder.
    nichols : bool
        Also read the stored open-loop responses (Nichols clouds).

    Returns
    -------
    DispersionResults
        The finished cases of every (slice, axis).

    Raises
    ------
    DispersionStoreError
        Not a run folder.
    """
    store = RunStore.read(out)
    m = store.manifest
    try:
        spec = spec_from_dict(m["spec"], source=m.get("spec_source", str(out)))
    except (KeyError, RocketlinError) as exc:
        raise DispersionStoreError(
            f"{out}: the manifest's specification is unreadable ({exc})"
        ) from None
    slices = []
    for key, entry in m.get("entries", {}).items():
        recs = list(store.records(key).values())
        resp = store.nichols(key) if nichols else None
        slices.append(slice_from_records(entry, recs, nichols=resp))
    return DispersionResults(
        vehicle=m.get("vehicle", ""), slices=tuple(slices), spec=spec, n_cases=int(m.get("n_cases", 0)),
        out=str(out), worst_cases=load_worst_cases(out),
    )  # fmt: skip


WORST_CASES_FILE = "worst_cases.json"


def save_worst_cases(out: str | Path, cases: Sequence) -> Path:
    """Write ``cases`` to ``out/worst_cases.json``.

    Parameters
    ----------
    out : str or path-like
        The run's output folder (it must exist).
    cases : sequence of SliceWorstCase
        The worst cases to store.

    Returns
    -------
    Path
        The file written.
    """
    import json

    path = Path(out) / WORST_CASES_FILE
    data = {"format": 1, "worst_cases": [c.to_dict() for c in cases]}
    path.write_text(json.dumps(data, indent=1, allow_nan=True), encoding="utf-8")
    return path


def load_worst_cases(out: str | Path) -> tuple:
    """The worst cases stored in ``out`` (empty when the run computed none).

    Parameters
    ----------
    out : str or path-like
        A run's output folder.

    Returns
    -------
    tuple of SliceWorstCase

    Raises
    ------
    DispersionStoreError
        The file exists but cannot be read.
    """
    import json

    from .box import SliceWorstCase

    path = Path(out) / WORST_CASES_FILE
    if not path.exists():
        return ()
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return tuple(SliceWorstCase.from_dict(d) for d in data["worst_cases"])
    except (OSError, ValueError, KeyError, TypeError, RocketlinError) as exc:
        raise DispersionStoreError(f"{path}: unreadable worst cases ({exc})") from None
