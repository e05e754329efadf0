"""Render a report's figures once each, in parallel across the cores, as PNG images.

A :class:`FigureJob` names a builder of :mod:`rocketlin.report.figures` and its arguments;
:func:`render_figures` draws every job once (Agg) and returns the PNG bytes that both the HTML
pages (embedded) and the PDF pages (placed on A4 pages) use: no figure is drawn twice.

With more than one job and more than one core, the jobs are split over worker processes forked
from this one (they inherit the jobs' data: nothing is pickled but the PNG bytes coming back).
Where ``fork`` is unavailable (Windows, macOS' default), or ``workers=1``, they are drawn here;
a worker that dies (killed, out of memory) costs nothing but time: what it had not returned is
drawn here.
Identical jobs (same builder, same arguments) are drawn once: they are keyed by the job key.
With a :class:`~rocketlin.report.cache.FigureCache`, a figure drawn by an earlier run from the
same data and the same code is taken from it instead of being drawn.
"""

from __future__ import annotations

import io
import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

__all__ = ["FigureJob", "render_figures", "default_workers", "figure_png"]


@dataclass(frozen=True)
class FigureJob:
    """One figure to draw.

    Attributes
    ----------
    key : str
        Unique name of the figure in the report (also its cache key).
    builder : callable
        Returns a matplotlib Figure from ``args``.
    args : tuple
        Positional arguments of ``builder``.
    cacheable : bool
        Whether the figure may be taken from (and stored in) a cross-run figure cache.
    """

    key: str
    builder: Callable
    args: tuple = field(default=())
    cacheable: bool = True


def default_workers(n_jobs: int) -> int:
    """Worker processes for ``n_jobs`` figures: the usable cores, at most 8, at most the jobs."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, 8, n_jobs))


def figure_png(fig, dpi: float) -> bytes:
    """PNG bytes of a matplotlib Figure: opaque 8-bit RGB (the PDF embeds such data as it is),
    fast zlib level (the encoder was a third of the report's time at the default level 6)."""
    from PIL import Image

    fig.set_dpi(dpi)
    fig.canvas.draw()
    rgba = fig.canvas.buffer_rgba()
    img = Image.frombuffer("RGBA", (rgba.shape[1], rgba.shape[0]), rgba, "raw", "RGBA", 0, 1)
    buf = io.BytesIO()
    img.convert("RGB").save(buf, format="png", compress_level=1)
    return buf.getvalue()


def _png(job: FigureJob, dpi: float) -> bytes:
    return figure_png(job.builder(*job.args), dpi)


_JOBS: Sequence[FigureJob] = ()  # set in each forked worker by its initializer only


def _init_worker(jobs: Sequence[FigureJob]) -> None:
    global _JOBS
    _JOBS = jobs


def _render_index(args: tuple[int, float]) -> bytes:
    i, dpi = args
    return _png(_JOBS[i], dpi)


def render_figures(
    jobs: Sequence[FigureJob],
    *,
    dpi: float = 100.0,
    workers: int | None = None,
    on_done: Callable[[str], None] | None = None,
    cache=None,
) -> dict[str, bytes]:
    """PNG bytes of every job, by key (module docstring).

    Parameters
    ----------
    jobs : sequence of FigureJob
    dpi : float
        Resolution, dots per inch.
    workers : int, optional
        Worker processes (default :func:`default_workers`); 1 draws in this process.
    on_done : callable, optional
        Called with each key as its figure is finished.
    cache : FigureCache, optional
        Figures found there are not drawn; those drawn are stored there.

    Returns
    -------
    dict of str to bytes
    """
    unique: dict[str, FigureJob] = {}
    for job in jobs:
        unique.setdefault(job.key, job)
    out: dict[str, bytes] = {}
    digests: dict[str, str | None] = {}
    if cache is not None:
        from .cache import job_digest, source_fingerprint

        fingerprint = source_fingerprint()
        for job in unique.values():
            if not job.cacheable:
                continue
            digests[job.key] = job_digest(job.builder, job.args, dpi, fingerprint)
            hit = cache.get(digests[job.key])
            if hit is not None:
                out[job.key] = hit
                if on_done is not None:
                    on_done(job.key)
    todo = [job for job in unique.values() if job.key not in out]
    drawn = _draw(todo, dpi, workers, on_done)
    if cache is not None:
        for key, png in drawn.items():
            cache.put(digests.get(key), png)
        cache.prune()
    return {**out, **drawn}


def _draw(todo, dpi, workers, on_done) -> dict[str, bytes]:
    n = default_workers(len(todo)) if workers is None else max(1, min(int(workers), len(todo) or 1))
    can_fork = (
        sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()
    )
    out: dict[str, bytes] = {}
    if not todo:
        return out
    if n <= 1 or not can_fork:
        for job in todo:
            out[job.key] = _png(job, dpi)
            if on_done is not None:
                on_done(job.key)
        return out
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    import matplotlib.backends.backend_agg  # noqa: F401 - imported once here, not in every worker
    import matplotlib.figure  # noqa: F401

    ctx = multiprocessing.get_context("fork")
    # heaviest first keeps the cores busy to the end (the history and overlay figures)
    order = sorted(range(len(todo)), key=lambda i: -_weight(todo[i]))
    try:
        with ProcessPoolExecutor(n, mp_context=ctx, initializer=_init_worker,
                                 initargs=(todo,)) as pool:  # fmt: skip
            futures = {i: pool.submit(_render_index, (i, dpi)) for i in order}
            for i in order:
                out[todo[i].key] = futures[i].result()
                if on_done is not None:
                    on_done(todo[i].key)
    except BrokenProcessPool:
        pass  # a worker died (killed, out of memory): draw what is missing here
    for job in todo:
        if job.key not in out:
            out[job.key] = _png(job, dpi)
            if on_done is not None:
                on_done(job.key)
    return out


def _weight(job: FigureJob) -> int:
    name = getattr(job.builder, "__name__", "")
    return {"history_figure": 3, "overlay_figure": 2, "schedule_figure": 2}.get(name, 1)
