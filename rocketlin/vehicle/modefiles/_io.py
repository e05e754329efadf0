"""Small file helpers shared by the mode-file readers and writers (private)."""

from __future__ import annotations

import os
from pathlib import Path

from ...errors import ModeDataError


def source_name(path: str | os.PathLike) -> str:
    """The path as given, as a string (for messages and ``source`` fields)."""
    return os.fspath(path)


def read_bytes(path: str | os.PathLike, what: str) -> bytes:
    """Read a whole file or raise :class:`ModeDataError` naming it."""
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise ModeDataError(f"{source_name(path)}: {what} file not found") from None
    except OSError as exc:
        raise ModeDataError(f"{source_name(path)}: cannot read {what} file: {exc}") from None


def write_bytes(path: str | os.PathLike, data: bytes, what: str) -> Path:
    """Write ``data`` to ``path`` (creating nothing else) or raise :class:`ModeDataError`."""
    p = Path(path)
    try:
        p.write_bytes(data)
    except OSError as exc:
        raise ModeDataError(f"{source_name(path)}: cannot write {what} file: {exc}") from None
    return p
