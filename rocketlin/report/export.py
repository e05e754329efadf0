"""Machine-readable margin results: ``margins.json`` (complete) and ``margins.csv`` (one row per
slice and axis).

``margins.json`` follows the JSON Schema :data:`MARGINS_SCHEMA` (``margins.schema.json`` beside
this module, shipped with the package). A missing or undefined value (NaN: a delay margin of a loop
with no gain crossover, a margin the loop does not have) is ``null``; an infinite margin is the
string ``"inf"`` or ``"-inf"`` (JSON has no infinity); counts (unstable poles, encirclements,
states) are integers; complex arrays are ``{"real": [...], "imag": [...]}``.

``margins.csv`` has one rule for missing values: an empty cell (never ``nan``); infinite values
are ``inf``/``-inf``; counts are integers.

:func:`json_safe` and :func:`from_json_safe` (NaN as ``"nan"``) serve the baseline files.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from .. import __version__
from ..plot.quantities import MARGIN_QUANTITIES, worst_mode_verdict
from .tables import status_of

__all__ = [
    "json_safe",
    "from_json_safe",
    "margins_document",
    "margins_json",
    "margins_csv",
    "CSV_COLUMNS",
    "MARGINS_SCHEMA",
    "margins_schema",
]

MARGINS_SCHEMA = Path(__file__).with_name("margins.schema.json")
"""Path of the JSON Schema (draft 2020-12) of ``margins.json``."""


def margins_schema() -> dict[str, Any]:
    """The JSON Schema of ``margins.json`` as a dict (:data:`MARGINS_SCHEMA`)."""
    return json.loads(MARGINS_SCHEMA.read_text(encoding="utf-8"))


_NONFINITE = {"inf": math.inf, "-inf": -math.inf, "nan": math.nan}


def json_safe(value: Any) -> Any:
    """Plain data with non-finite floats replaced by ``"inf"``, ``"-inf"``, ``"nan"``."""
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return value
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def from_json_safe(value: Any) -> Any:
    """The inverse of :func:`json_safe` (strings ``"inf"``, ``"-inf"``, ``"nan"`` → floats)."""
    if isinstance(value, str) and value in _NONFINITE:
        return _NONFINITE[value]
    if isinstance(value, dict):
        return {k: from_json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [from_json_safe(v) for v in value]
    return value


def _document_value(value: Any) -> Any:
    """margins.json values: NaN → None, ±inf → "inf"/"-inf", integral counts stay ints."""
    if isinstance(value, float):
        if math.isnan(value):
            return None
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return value
    if isinstance(value, dict):
        out = {k: _document_value(v) for k, v in value.items()}
        if out.get("unit") == "-":  # a verdict on a count (unstable poles): integers
            for key in ("value", "required"):
                v = out.get(key)
                if isinstance(v, float) and v.is_integer():
                    out[key] = int(v)
        return out
    if isinstance(value, list | tuple):
        return [_document_value(v) for v in value]
    return value


def margins_document(vehicle, results: Sequence) -> dict[str, Any]:
    """Everything computed, as plain data: vehicle, criteria and every SliceMargins.to_dict().

    Values are as ``margins.json`` writes them (module docstring): ``None`` for NaN, strings for
    ±inf, integers for counts.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle analysed.
    results : sequence of SliceMargins
        The margins of every (slice, axis).

    Returns
    -------
    dict
        JSON-ready data.
    """
    return _document_value(
        {
            "format": "rocketlin-margins",
            "format_version": 2,
            "rocketlin_version": __version__,
            "vehicle": vehicle.name,
            "source": vehicle.source,
            "criteria": asdict(vehicle.criteria),
            "passed": all(r.passed for r in results),
            "results": [dict(r.to_dict(), status=status_of(r)) for r in results],
        }
    )


def margins_json(vehicle, results: Sequence) -> str:
    """``margins.json`` text (strict JSON, valid against :data:`MARGINS_SCHEMA`).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle analysed.
    results : sequence of SliceMargins
        The margins of every (slice, axis).

    Returns
    -------
    str
        JSON text.
    """
    return json.dumps(margins_document(vehicle, results), indent=1, allow_nan=False) + "\n"


def _count(q, value):
    """Counts (unit "-") as integers."""
    if q.unit == "-" and value is not None and math.isfinite(value) and float(value).is_integer():
        return int(value)
    return value


_UNIT_SUFFIX = {"dB": "db", "deg": "deg", "s": "s", "-": "count"}

CSV_COLUMNS: tuple[str, ...] = (
    "vehicle", "slice", "t_s", "axis", "status", "stable", "n_states", "delay_s",
    *(f"{q.name}_{_UNIT_SUFFIX[q.unit]}" for q in MARGIN_QUANTITIES),
    "rigid_crossover_rad_s", "aero_frequency_rad_s", "rigid_gm_frequency_rad_s",
    "worst_mode", "worst_mode_margin", "worst_mode_unit", "failed_criteria", "error",
)  # fmt: skip


def _num(v) -> str:
    """A CSV number: empty for missing (None or NaN), ``inf``/``-inf``, integers as integers."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, int):
        return str(v)
    f = float(v)
    if math.isnan(f):
        return ""
    if math.isinf(f):
        return "inf" if f > 0 else "-inf"
    return repr(f)


def margins_csv(results: Sequence) -> str:
    """``margins.csv`` text: one row per (slice, axis), :data:`CSV_COLUMNS` (module docstring).

    Parameters
    ----------
    results : sequence of SliceMargins
        The margins of every (slice, axis).

    Returns
    -------
    str
        CSV text.
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in results:
        rep = r.report
        cls = rep.classified if rep is not None else None
        worst = worst_mode_verdict(r)
        row = [r.vehicle, r.slice_name, repr(float(r.t)), r.axis, status_of(r),
               "" if rep is None else str(rep.stable).lower(), r.n_states, repr(float(r.delay))]  # fmt: skip
        row += [_num(_count(q, q.value(r))) for q in MARGIN_QUANTITIES]
        row += [
            _num(
                None
                if cls is None or cls.rigid_crossover is None
                else cls.rigid_crossover.frequency
            ),
            _num(None if cls is None else cls.aero_frequency),
            _num(None if cls is None else cls.rigid_gm_frequency),
            "" if worst is None else worst.name.rsplit(".", 1)[0],
            "" if worst is None else _num(worst.value),
            "" if worst is None else worst.unit,
            "" if rep is None else ";".join(v.name for v in rep.verdicts if v.failed),
            r.error or "",
        ]
        w.writerow(row)
    return buf.getvalue()
