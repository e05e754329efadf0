"""A figure cache across report runs: a chart whose data has not changed is not drawn again.

A report's charts cost most of its time; rerunning a report after an edit that touches one slice,
or after a change of the report's text only, would draw the same charts again. A
:class:`FigureCache` keeps every rendered PNG in a folder under a key that is the SHA-256 of
everything the image depends on (:func:`job_digest`):

- the builder (module and name) and its arguments, serialised with :mod:`pickle` (the loop
  views' frequency responses, margin reports, criteria, vehicle: every array byte, every float
  exactly);
- the resolution (dpi);
- the source of the whole rocketlin package, and the matplotlib version and its ``rcParams``
  (any code or style change makes every key new: a stale chart is never served).

A key that cannot be computed (an argument that does not pickle) means the figure is drawn, never
a wrong image. A cached file that is not a whole PNG is ignored and drawn again. The folder is
bounded (``max_bytes``): the least recently used images are deleted first. Files are written
atomically (a temporary file renamed), so concurrent reports may share the folder.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
from collections.abc import Callable
from pathlib import Path

__all__ = ["FigureCache", "default_cache_folder", "job_digest", "source_fingerprint", "CACHE_ENV"]

CACHE_ENV = "ROCKETLIN_CACHE_DIR"
"""Environment variable naming the figure cache folder of ``rocketlin report`` (``off``: none)."""

_FORMAT = b"rocketlin-figure-cache-1"
_PNG_HEAD = b"\x89PNG\r\n\x1a\n"
_PNG_TAIL = b"IEND\xaeB`\x82"


def default_cache_folder() -> Path | None:
    """The folder ``rocketlin report`` caches its figures in, or None when caching is off.

    ``$ROCKETLIN_CACHE_DIR`` when set (``off``, ``0`` or empty: no cache), else
    ``$XDG_CACHE_HOME/rocketlin/figures``, else ``~/.cache/rocketlin/figures``.
    """
    env = os.environ.get(CACHE_ENV)
    if env is not None:
        return None if env.strip().lower() in ("", "0", "off", "no", "none") else Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "rocketlin" / "figures"


def source_fingerprint() -> bytes:
    """SHA-256 of every ``.py`` file of the rocketlin package, the matplotlib version and its
    current ``rcParams``: what a chart's pixels depend on besides its data."""
    import matplotlib

    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256(_FORMAT)
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    h.update(matplotlib.__version__.encode())
    # the raw dict: reading "backend" through rcParams would import pyplot (seconds)
    style = sorted((k, repr(v)) for k, v in dict.items(matplotlib.rcParams)
                   if not k.startswith("backend"))  # fmt: skip
    h.update(repr(style).encode())
    return h.digest()


def job_digest(builder: Callable, args: tuple, dpi: float, fingerprint: bytes) -> str | None:
    """The cache key of one figure (module docstring), hex; None when ``args`` do not pickle.

    Parameters
    ----------
    builder : callable
        Builds the matplotlib Figure from ``args``.
    args : tuple
    dpi : float
    fingerprint : bytes
        :func:`source_fingerprint`.
    """
    try:
        data = pickle.dumps(args, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:  # noqa: BLE001 - anything unpicklable: no key, the figure is drawn
        return None
    h = hashlib.sha256(fingerprint)
    name = f"{getattr(builder, '__module__', '')}.{getattr(builder, '__qualname__', repr(builder))}"
    h.update(name.encode())
    h.update(repr(float(dpi)).encode())
    h.update(data)
    return h.hexdigest()


class FigureCache:
    """PNG images by key in ``folder`` (module docstring).

    Parameters
    ----------
    folder : path
        Created when first written.
    max_bytes : int
        Size bound of the folder, bytes (default 256 MiB).
    """

    def __init__(self, folder: str | os.PathLike, *, max_bytes: int = 256 * 2**20) -> None:
        self.folder = Path(folder)
        self.max_bytes = int(max_bytes)
        self.hits = 0
        self.misses = 0

    def _path(self, key: str) -> Path:
        return self.folder / key[:2] / f"{key}.png"

    def get(self, key: str | None) -> bytes | None:
        """The PNG stored under ``key``, or None (not there, unreadable, not a whole PNG)."""
        if key is None:
            self.misses += 1
            return None
        path = self._path(key)
        try:
            data = path.read_bytes()
        except OSError:
            self.misses += 1
            return None
        if not (data.startswith(_PNG_HEAD) and data.endswith(_PNG_TAIL)):
            self.misses += 1
            return None
        try:
            os.utime(path)  # least recently used is pruned first
        except OSError:
            pass
        self.hits += 1
        return data

    def put(self, key: str | None, png: bytes) -> None:
        """Store ``png`` under ``key`` (atomically); a folder that cannot be written is skipped."""
        if key is None:
            return
        path = self._path(key)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".png")
            try:
                with os.fdopen(fd, "wb") as f:
                    f.write(png)
                os.replace(tmp, path)
            except BaseException:
                os.unlink(tmp)
                raise
        except OSError:
            return

    def prune(self) -> None:
        """Delete the least recently used images until the folder is within ``max_bytes``."""
        try:
            files = [(p.stat(), p) for p in self.folder.glob("*/*.png")]
        except OSError:
            return
        total = sum(s.st_size for s, _ in files)
        for s, p in sorted(files, key=lambda sp: sp[0].st_mtime):
            if total <= self.max_bytes:
                break
            try:
                p.unlink()
                total -= s.st_size
            except OSError:
                pass
