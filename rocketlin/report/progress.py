"""Progress bars for multi-slice runs (tqdm), silent when asked or when stderr is not a terminal."""

from __future__ import annotations

import sys
from contextlib import contextmanager

__all__ = ["progress_bar"]


@contextmanager
def progress_bar(total: int, *, description: str, quiet: bool = False, stream=None):
    """A context giving a callback that advances a tqdm bar by one per call.

    The bar is shown only for ``total > 1``, without ``quiet``, and when ``stream`` (default
    ``sys.stderr``) is a terminal; otherwise the callback does nothing.
    """
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    show = total > 1 and not quiet and bool(isatty and isatty())
    if not show:
        yield _noop
        return
    from tqdm import tqdm

    bar = tqdm(total=total, desc=description, file=stream, unit="loop", leave=False)
    try:

        def advance(item=None) -> None:
            label = getattr(item, "slice_name", item)
            if label is not None:
                bar.set_postfix_str(f"{label} {getattr(item, 'axis', '')}".strip(), refresh=False)
            bar.update(1)

        yield advance
    finally:
        bar.close()


def _noop(item=None) -> None:
    return None
