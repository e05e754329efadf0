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

:class:`FigurePool` does the same in the background: ``rocketlin report`` submits the slices'
charts as soon as their margins exist and computes the flight-wide margins while the workers
draw (:func:`render_figures` is a pool used at once).
"""

from __future__ import annotations

import io
import multiprocessing
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from .._processes import available_cores, can_fork

__all__ = ["FigureJob", "FigurePool", "render_figures", "default_workers", "figure_png"]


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
    return max(1, min(available_cores(), 8, n_jobs))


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
    with FigurePool(dpi=dpi, workers=workers, on_done=on_done, cache=cache) as pool:
        pool.submit(jobs)
        return pool.result()


class FigurePool:
    """Figures drawn in the background while this process goes on (module docstring).

    :meth:`submit` returns at once: the figures it is given are looked up in the cache and the
    others start drawing in worker processes forked at that moment (each batch of jobs is
    inherited by its own workers, nothing is pickled but the PNG bytes coming back), so the
    caller can compute something else meanwhile; :meth:`result` waits for them. A batch that
    gets one worker (one figure, one core, no ``fork``), or comes while an earlier batch's
    workers run, is drawn in this process by :meth:`result`, before it waits for the workers. Used as a context manager, the workers are stopped and the cache pruned
    on exit.

    Parameters
    ----------
    dpi : float
        Resolution, dots per inch.
    workers : int, optional
        Worker processes per batch (default :func:`default_workers`); 1 draws in this process.
    on_done : callable, optional
        Called with each key as its figure is finished.
    cache : FigureCache, optional
        Figures found there are not drawn; those drawn are stored there.
    """

    def __init__(self, *, dpi: float = 100.0, workers: int | None = None,
                 on_done: Callable[[str], None] | None = None, cache=None) -> None:  # fmt: skip
        self.dpi = float(dpi)
        self.workers = workers
        self.on_done = on_done
        self.cache = cache
        self._jobs: dict[str, FigureJob] = {}
        self._png: dict[str, bytes] = {}
        self._digest: dict[str, str | None] = {}
        self._futures: dict[str, object] = {}
        self._local: list[str] = []
        self._executors: list = []
        self._fingerprint: bytes | None = None
        self._pending: list[FigureJob] = []

    def __enter__(self) -> FigurePool:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def submit(self, jobs: Sequence[FigureJob], *, start: bool = True) -> None:
        """Start drawing ``jobs`` (those with a key not seen before; cache hits are not drawn).

        ``start=False`` only looks them up in the cache: the others wait (:attr:`pending`)
        until :meth:`start`, the next submission or :meth:`result`.
        """
        todo = self._pending
        self._pending = []
        for job in jobs:
            if job.key in self._jobs:
                continue
            self._jobs[job.key] = job
            if self.cache is not None and job.cacheable:
                from .cache import job_digest, source_fingerprint

                if self._fingerprint is None:
                    self._fingerprint = source_fingerprint()
                self._digest[job.key] = job_digest(
                    job.builder, job.args, self.dpi, self._fingerprint
                )
                hit = self.cache.get(self._digest[job.key])
                if hit is not None:
                    self._done(job.key, hit, store=False)
                    continue
            todo.append(job)
        if not start:
            self._pending = todo
            return
        if not todo:
            return
        n = (default_workers(len(todo)) if self.workers is None
             else max(1, min(int(self.workers), len(todo))))  # fmt: skip
        if n <= 1 or not can_fork() or self._executors:  # no fork beside a running pool's thread
            self._local += [job.key for job in todo]
            return
        from concurrent.futures import ProcessPoolExecutor

        import matplotlib.backends.backend_agg  # noqa: F401 - imported once here, not in every worker
        import matplotlib.figure  # noqa: F401

        ctx = multiprocessing.get_context("fork")
        pool = ProcessPoolExecutor(n, mp_context=ctx, initializer=_init_worker, initargs=(todo,))
        self._executors.append(pool)
        # heaviest first keeps the cores busy to the end (the history and overlay figures)
        for i in sorted(range(len(todo)), key=lambda i: -_weight(todo[i])):
            self._futures[todo[i].key] = pool.submit(_render_index, (i, self.dpi))

    @property
    def pending(self) -> int:
        """Figures submitted with ``start=False`` and not in the cache: still to draw."""
        return len(self._pending)

    def start(self) -> None:
        """Start drawing the :attr:`pending` figures."""
        self.submit(())

    def result(self, keys: Sequence[str] | None = None) -> dict[str, bytes]:
        """PNG bytes by key of ``keys`` (default: every job submitted), waiting for them.

        Figures of a worker that died (killed, out of memory) are drawn here.
        """
        from concurrent.futures.process import BrokenProcessPool

        if self._pending:
            self.start()
        wanted = list(self._jobs) if keys is None else list(keys)
        for key in [k for k in self._local if k in wanted]:  # this process' share first
            self._local.remove(key)
            self._done(key, _png(self._jobs[key], self.dpi))
        for key in wanted:
            fut = self._futures.pop(key, None)
            if fut is not None:
                try:
                    self._done(key, fut.result())
                except BrokenProcessPool:
                    pass  # drawn below
            if key not in self._png:
                self._done(key, _png(self._jobs[key], self.dpi))
        return {k: self._png[k] for k in wanted}

    def close(self) -> None:
        """Stop the workers (figures not fetched are dropped) and prune the cache."""
        for pool in self._executors:
            pool.shutdown(wait=True, cancel_futures=True)
        self._executors.clear()
        self._futures.clear()
        if self.cache is not None:
            self.cache.prune()

    def _done(self, key: str, png: bytes, *, store: bool = True) -> None:
        if key in self._png:
            return
        self._png[key] = png
        if store and self.cache is not None:
            self.cache.put(self._digest.get(key), png)
        if self.on_done is not None:
            self.on_done(key)


def _weight(job: FigureJob) -> int:
    name = getattr(job.builder, "__name__", "")
    return {"history_figure": 3, "overlay_figure": 2, "schedule_figure": 2}.get(name, 1)
