"""Machine-readable margin results: ``margins.json`` (complete) and ``margins.csv`` (one row per
slice and axis).

JSON has no infinity or NaN, so non-finite floats are written as the strings ``"inf"``,
``"-inf"`` and ``"nan"`` (:func:`json_safe`; :func:`from_json_safe` reads them back); complex
arrays are ``{"real": [...], "imag": [...]}`` as the result objects' ``to_dict`` gives them.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from dataclasses import asdict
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
]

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


def margins_document(vehicle, results: Sequence) -> dict[str, Any]:
    """Everything computed, as plain data: vehicle, criteria and every SliceMargins.to_dict()."""
    return {
        "format": "rocketlin-margins",
        "format_version": 2,
        "rocketlin_version": __version__,
        "vehicle": vehicle.name,
        "source": vehicle.source,
        "criteria": asdict(vehicle.criteria),
        "passed": all(r.passed for r in results),
        "results": [dict(r.to_dict(), status=status_of(r)) for r in results],
    }


def margins_json(vehicle, results: Sequence) -> str:
    """``margins.json`` text (strict JSON)."""
    return (
        json.dumps(json_safe(margins_document(vehicle, results)), indent=1, allow_nan=False) + "\n"
    )


_UNIT_SUFFIX = {"dB": "db", "deg": "deg", "s": "s", "-": "count"}

CSV_COLUMNS: tuple[str, ...] = (
    "vehicle", "slice", "t_s", "axis", "status", "stable", "n_states", "delay_s",
    *(f"{q.name}_{_UNIT_SUFFIX[q.unit]}" for q in MARGIN_QUANTITIES),
    "rigid_crossover_rad_s", "aero_frequency_rad_s", "rigid_gm_frequency_rad_s",
    "worst_mode", "worst_mode_margin", "worst_mode_unit", "failed_criteria", "error",
)  # fmt: skip


def _num(v) -> str:
    if v is None:
        return ""
    return repr(float(v))


def margins_csv(results: Sequence) -> str:
    """``margins.csv`` text: one row per (slice, axis), :data:`CSV_COLUMNS`; empty cells for none."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in results:
        rep = r.report
        cls = rep.classified if rep is not None else None
        worst = worst_mode_verdict(r)
        row = [r.vehicle, r.slice_name, repr(float(r.t)), r.axis, status_of(r),
               "" if rep is None else str(rep.stable).lower(), r.n_states, repr(float(r.delay))]  # fmt: skip
        row += [_num(q.value(r)) for q in MARGIN_QUANTITIES]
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
