"""Where the batches run: in this process, in a local process pool, or on a Dask cluster.

Every executor takes the worker function, a mapping key → payload (one slice task per slice and
axis, wrapped in :class:`~rocketlin.dispersions._portable.Portable` so that frozen objects
pickle) and a list of ``(key, *args)`` batches, and yields ``(key, result)`` as batches complete:
one pool serves all the slices and axes of a run. Results carry their case indices, so the order
of completion does not matter. Whatever the executor, each batch runs on one BLAS thread
(:mod:`rocketlin.dispersions._blas`), so results are the same bit for bit.

* :class:`SerialExecutor`: one batch after the other, here.
* :class:`ProcessExecutor` (the default): :class:`concurrent.futures.ProcessPoolExecutor` with
  ``spawn`` workers, all cores by default. BLAS libraries start one thread per core in every
  process, and k processes × k threads on k cores run several times slower (measured 5× on two
  cores for the heavy launcher's loops): the workers are started with ``OMP_NUM_THREADS``,
  ``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS`` (and their kin) set to 1 in their environment,
  read by the BLAS when NumPy loads in the new process; the parent's environment is restored as
  soon as the workers exist. As with any ``spawn`` pool, a script that starts a run must guard
  its entry point with ``if __name__ == "__main__":`` (notebooks, the CLI and pytest need
  nothing).
* :class:`DaskExecutor`: Dask ``distributed`` — a scheduler address (``tcp://host:8786``), or a
  ``Client`` the caller made (e.g. on a ``LocalCluster``). The payload is scattered to every
  worker once; each batch is one task. Dask's nanny already sets one BLAS thread per worker
  process (configuration ``distributed.nanny.pre-spawn-environ``).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from .._frozen import value_object
from .._processes import available_cores
from ..errors import RocketlinError
from ._errors import DispersionRunError

__all__ = ["Executor", "SerialExecutor", "ProcessExecutor", "DaskExecutor", "available_cores"]

_THREAD_VARS = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "BLIS_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)


@contextlib.contextmanager
def _single_thread_environment():
    saved = {k: os.environ.get(k) for k in _THREAD_VARS}
    os.environ.update({k: "1" for k in _THREAD_VARS})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class Executor:
    """Base of the executors.

    ``map_batches(fn, payloads, batches)`` runs ``fn(payloads[key], *args)`` for every
    ``(key, *args)`` in ``batches`` and yields ``(key, result)`` pairs in completion order.
    """

    @property
    def workers(self) -> int | None:
        """Parallel workers, None when not known before connecting."""
        return 1

    def map_batches(
        self, fn: Callable[..., Any], payloads: Mapping[Any, Any], batches: Sequence[tuple]
    ) -> Iterator[tuple[Any, Any]]:  # pragma: no cover - interface
        """Yield ``(key, fn(payloads[key], *args))`` for every ``(key, *args)``."""
        raise NotImplementedError


@value_object
@dataclass(frozen=True)
class SerialExecutor(Executor):
    """Run every batch in this process, in order."""

    def map_batches(self, fn, payloads, batches):
        """Yield ``(key, fn(payloads[key], *args))`` in order."""
        for key, *args in batches:
            yield key, fn(payloads[key], *args)


def _keyed(fn, key, payload, *args):
    return key, fn(payload, *args)


@value_object
@dataclass(frozen=True)
class ProcessExecutor(Executor):
    """A local process pool.

    Parameters
    ----------
    max_workers : int or None
        Worker processes (default: all cores available to this process).
    """

    max_workers: int | None = None

    def __post_init__(self) -> None:
        if self.max_workers is not None and not (
            isinstance(self.max_workers, int) and self.max_workers >= 1
        ):
            raise RocketlinError(
                f"ProcessExecutor: max_workers must be ≥ 1; got {self.max_workers!r}"
            )

    @property
    def workers(self) -> int:
        """Number of worker processes."""
        return self.max_workers or available_cores()

    def map_batches(self, fn, payloads, batches):
        """Submit all batches to the pool; yield results as they complete."""
        if not batches:
            return
        n = min(self.workers, len(batches))
        ctx = multiprocessing.get_context("spawn")
        with _single_thread_environment():
            pool = ProcessPoolExecutor(max_workers=n, mp_context=ctx)
            futures = [pool.submit(_keyed, fn, key, payloads[key], *args) for key, *args in batches]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        except BrokenProcessPool as exc:
            raise DispersionRunError(
                "a worker process of the pool died; when a run is started from a script, guard "
                'its entry point with `if __name__ == "__main__":` (spawned workers import the '
                f"main module) ({exc})"
            ) from exc
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


@value_object
@dataclass(frozen=True)
class DaskExecutor(Executor):
    """Dask distributed: a scheduler ``address`` or an existing ``client``.

    Parameters
    ----------
    address : str, optional
        Scheduler address, e.g. ``'tcp://10.0.0.5:8786'``; a client is opened and closed per run.
    client : distributed.Client, optional
        A client the caller owns (left open).
    """

    address: str | None = None
    client: Any = None

    def __post_init__(self) -> None:
        if (self.address is None) == (self.client is None):
            raise RocketlinError("DaskExecutor: give exactly one of address= or client=")

    @property
    def workers(self) -> int | None:
        """Threads over all workers of the client's cluster (None for an address)."""
        if self.client is None:
            return None
        info = self.client.scheduler_info()
        return max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))

    @contextlib.contextmanager
    def _client(self):
        if self.client is not None:
            yield self.client
            return
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - optional dependency
            raise RocketlinError(
                "DaskExecutor needs dask.distributed: pip install 'rocketlin[dask]'"
            ) from None
        try:
            client = Client(self.address, set_as_default=False, timeout="30s")
        except OSError as exc:
            raise RocketlinError(
                f"DaskExecutor: cannot reach the Dask scheduler at {self.address!r} ({exc})"
            ) from None
        try:
            yield client
        finally:
            client.close()

    def map_batches(self, fn, payloads, batches):
        """Scatter each payload once, submit one task per batch, yield results as they complete."""
        if not batches:
            return
        from distributed import as_completed as dask_completed

        with self._client() as client:
            keys = list(payloads)
            shared = dict(
                zip(
                    keys,
                    client.scatter([payloads[k] for k in keys], broadcast=True, hash=False),
                    strict=True,
                )
            )
            futures = [
                client.submit(_keyed, fn, key, shared[key], *args, pure=False)
                for key, *args in batches
            ]
            try:
                for fut in dask_completed(futures, loop=client.loop):
                    yield fut.result()
            finally:
                client.cancel(futures)
                client.cancel(list(shared.values()))
