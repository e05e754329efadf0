"""Hold the BLAS libraries of this process to one thread while dispersed cases run.

Why: the margin engine works on many small matrices (tens of states). A multi-threaded BLAS
spends more on waking its threads than on the work (measured on the heavy launcher's max-q loop,
2 cores: 23 ms per analysis with one thread, 140 ms with two), k worker processes × k threads
oversubscribe the cores, and the thread count changes the rounding of some kernels — results
of the same case would differ in the last bits between a serial and a pooled run.

How: the OpenBLAS builds loaded in the process (NumPy's and SciPy's bundled
``scipy_openblas``, a system ``libopenblas``) are found in ``/proc/self/maps`` and set through their documented ``openblas_set_num_threads`` entry points
(with the symbol prefixes and suffixes those builds use); other BLAS builds through
:mod:`threadpoolctl` when it is installed, else they are left alone.

The thread count is process-wide, so nested and concurrent users (Dask worker threads) share one
reference count under a lock: the first one in sets one thread, the last one out restores the
previous count. This is the only module-level state of the dispersion layer, and it mirrors a
resource that is itself global to the process.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import threading

__all__ = ["single_blas_thread"]

_NAMES = (
    ("openblas_get_num_threads", "openblas_set_num_threads"),
    ("openblas_get_num_threads64_", "openblas_set_num_threads64_"),
    ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
    ("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
)
_LOCK = threading.Lock()
_STATE: dict = {"depth": 0, "restore": None}


def _openblas_controls() -> list[tuple]:
    paths = set()
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                parts = line.split()
                if len(parts) >= 6 and "openblas" in os.path.basename(parts[-1]).lower():
                    paths.add(parts[-1])
    except OSError:
        return []
    controls = []
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for get_name, set_name in _NAMES:
            getter, setter = getattr(lib, get_name, None), getattr(lib, set_name, None)
            if getter is not None and setter is not None:
                getter.restype, setter.argtypes = ctypes.c_int, [ctypes.c_int]
                controls.append((getter, setter))
    return controls


def _limit() -> object:
    """Set one thread; return what restores the previous setting.

    The OpenBLAS entry points come first: with them serial, pooled and Dask-thread runs give
    bit-identical results (checked by the tests), which threadpoolctl 3.8 did not on this
    machine. threadpoolctl serves other BLAS builds when it is installed.
    """
    controls = _openblas_controls()
    if controls:
        saved = [(setter, getter()) for getter, setter in controls]
        for _, setter in controls:
            setter(1)
        return lambda: [setter(n) for setter, n in saved]
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return lambda: None
    limiter = threadpool_limits(limits=1)
    return limiter.restore_original_limits


@contextlib.contextmanager
def single_blas_thread():
    """Context manager: one BLAS thread in this process inside the block (module docstring)."""
    with _LOCK:
        if _STATE["depth"] == 0:
            _STATE["restore"] = _limit()
        _STATE["depth"] += 1
    try:
        yield
    finally:
        with _LOCK:
            _STATE["depth"] -= 1
            if _STATE["depth"] == 0:
                restore, _STATE["restore"] = _STATE["restore"], None
                restore()
