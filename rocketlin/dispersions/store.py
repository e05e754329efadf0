"""Incremental output of a dispersion run, so an interrupted run keeps its cases and resumes.

Layout of an output folder::

    manifest.json                  what was run: vehicle and specification fingerprints, the
                                   specification itself, sampling, seed, number of cases, and one
                                   entry per (slice, axis) with its design columns
    <slice>.<axis>.jsonl           one JSON object per finished case (keys of
                                   :class:`~rocketlin.dispersions.engine.BatchResult` records;
                                   non-finite numbers as NaN / Infinity / -Infinity)
    <slice>.<axis>.nichols/        open-loop responses, one ``.npz`` per batch (``nominal.npz``
        <first>-<last>-<m>.npz     for case −1): ``case`` (m,), ``offsets`` (m+1,), ``omega``
                                   (K,) rad/s, ``response`` (K,) complex; case j's points are
                                   ``[offsets[j]:offsets[j+1]]``

A batch is written when it finishes: its responses first (to a temporary file renamed into
place), then its records appended and flushed. A case counts as finished once its record line is
complete; a torn last line (the process killed mid-write) is dropped on resume. Resuming checks
that the folder holds the same run (vehicle content, specification, sampling, seed, loop and grid
options, and for Latin-hypercube and corner designs the number of cases, on which they depend);
seeded random designs do not depend on the number of cases, so a random run can be extended.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from ._errors import DispersionStoreError
from .engine import BatchResult

__all__ = ["RunStore", "FORMAT", "entry_key"]

FORMAT = "rocketlin-dispersions/1"
_MANIFEST = "manifest.json"


def entry_key(slice_name: str, axis: str) -> str:
    """File-name-safe key of a (slice, axis)."""
    return f"{re.sub(r'[^A-Za-z0-9_.-]', '_', slice_name)}.{axis}"


def _write_json_atomic(path: Path, data: Any) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, allow_nan=True), encoding="utf-8")
    os.replace(tmp, path)


class RunStore:
    """An output folder (module docstring). Open it with :meth:`open` or :meth:`read`."""

    def __init__(self, root: Path, manifest: dict) -> None:
        self.root = root
        self.manifest = manifest

    # ----------------------------------------------------------------- opening
    @classmethod
    def open(
        cls, root: str | Path, *, identity: dict, header: dict, resume: bool = True
    ) -> RunStore:
        """Create or reopen ``root`` for a run with ``identity``.

        Parameters
        ----------
        root : path
        identity : dict
            What must match to resume (JSON data).
        header : dict
            Further manifest data (vehicle name, spec, number of cases …).
        resume : bool
            False discards the finished cases of a previous run in ``root``.

        Raises
        ------
        DispersionStoreError
            ``root`` holds a different run (and ``resume``), or is not a run folder.
        """
        root = Path(root)
        root.mkdir(parents=True, exist_ok=True)
        path = root / _MANIFEST
        entries: dict = {}
        n_cases = header.get("n_cases", 0)
        if path.exists():
            try:
                old = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, json.JSONDecodeError) as exc:
                raise DispersionStoreError(f"{path}: not a readable run manifest ({exc})") from None
            if old.get("format") != FORMAT:
                raise DispersionStoreError(
                    f"{path}: not a rocketlin dispersion run (format {old.get('format')!r})"
                )
            if resume:
                diff = sorted(
                    k for k in set(identity) | set(old.get("identity", {}))
                    if identity.get(k) != old.get("identity", {}).get(k)
                )  # fmt: skip
                if diff:
                    raise DispersionStoreError(
                        f"{root}: holds a different run (differs in {diff}); use another output "
                        "folder or start afresh (resume=False, CLI --fresh)"
                    )
                entries = old.get("entries", {})
                n_cases = max(n_cases, old.get("n_cases", 0))
            else:
                cls._clear(root, old)
        manifest = {
            "format": FORMAT,
            **header,
            "n_cases": n_cases,
            "identity": identity,
            "entries": entries,
        }
        store = cls(root, manifest)
        _write_json_atomic(path, manifest)
        return store

    @classmethod
    def read(cls, root: str | Path) -> RunStore:
        """Open an existing folder read-only (to load its results)."""
        root = Path(root)
        path = root / _MANIFEST
        try:
            manifest = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as exc:
            raise DispersionStoreError(f"{path}: not a readable run manifest ({exc})") from None
        if manifest.get("format") != FORMAT:
            raise DispersionStoreError(f"{path}: not a rocketlin dispersion run")
        return cls(root, manifest)

    @staticmethod
    def _clear(root: Path, manifest: dict) -> None:
        for key in manifest.get("entries", {}):
            (root / f"{key}.jsonl").unlink(missing_ok=True)
            folder = root / f"{key}.nichols"
            if folder.is_dir():
                for f in folder.glob("*.npz"):
                    f.unlink()
                folder.rmdir()
        (root / _MANIFEST).unlink(missing_ok=True)

    # ----------------------------------------------------------------- entries
    def add_entry(self, key: str, info: dict) -> None:
        """Record a (slice, axis) of the run in the manifest."""
        if self.manifest["entries"].get(key) != info:
            self.manifest["entries"][key] = info
            _write_json_atomic(self.root / _MANIFEST, self.manifest)

    def _lines(self, key: str) -> list[dict]:
        path = self.root / f"{key}.jsonl"
        if not path.exists():
            return []
        raw = path.read_bytes()
        good_end = raw.rfind(b"\n") + 1
        out = []
        for line in raw[:good_end].splitlines():
            if line.strip():
                out.append(json.loads(line))
        if good_end != len(raw):  # a torn last line: drop it
            with path.open("r+b") as fh:
                fh.truncate(good_end)
        return out

    def records(self, key: str) -> dict[int, dict]:
        """Finished records of ``key`` by case index."""
        return {r["case"]: r for r in self._lines(key)}

    def nichols(
        self, key: str, cases: set[int] | None = None
    ) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """Stored responses of ``key`` (only ``cases`` when given)."""
        folder = self.root / f"{key}.nichols"
        out: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        if not folder.is_dir():
            return out
        for f in sorted(folder.glob("*.npz")):
            with np.load(f) as z:
                case, off, w, lv = z["case"], z["offsets"], z["omega"], z["response"]
            for j, c in enumerate(case.tolist()):
                if cases is None or c in cases:
                    out[c] = (w[off[j] : off[j + 1]], lv[off[j] : off[j + 1]])
        return out

    # ----------------------------------------------------------------- writing
    def append(self, key: str, batch: BatchResult) -> None:
        """Write a finished batch: responses first, then the records."""
        if batch.nichols:
            folder = self.root / f"{key}.nichols"
            folder.mkdir(exist_ok=True)
            cases = sorted(batch.nichols)
            sizes = [batch.nichols[c][0].size for c in cases]
            name = (
                "nominal.npz"
                if cases == [-1]
                else f"{cases[0]:06d}-{cases[-1]:06d}-{len(cases)}.npz"
            )
            tmp = folder / (name + ".tmp.npz")
            np.savez(
                tmp,
                case=np.array(cases, dtype=np.int64),
                offsets=np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
                omega=np.concatenate([batch.nichols[c][0] for c in cases]),
                response=np.concatenate([batch.nichols[c][1] for c in cases]),
            )
            os.replace(tmp, folder / name)
        with (self.root / f"{key}.jsonl").open("a", encoding="utf-8") as fh:
            for r in batch.records:
                fh.write(json.dumps(r, allow_nan=True) + "\n")
            fh.flush()
