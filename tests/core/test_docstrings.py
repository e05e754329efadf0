"""Every public function and class documents its parameters, float parameters with their unit.

In the style of python-control's docstring test: walk ``__all__`` of rocketlin and its
sub-packages, parse each docstring with numpydoc, and fail on a signature parameter missing from
the Parameters section, or a parameter typed ``float`` whose description names no unit (a
dimensionless one says so: "dimensionless", "relative", "fraction", "ratio", a count …).
"""

from __future__ import annotations

import importlib
import inspect
import re

import pytest

docscrape = pytest.importorskip("numpydoc.docscrape")

PACKAGES = ("rocketlin", "rocketlin.analysis", "rocketlin.loops", "rocketlin.plant",
            "rocketlin.vehicle", "rocketlin.blocks", "rocketlin.report", "rocketlin.plot",
            "rocketlin.design", "rocketlin.dispersions", "rocketlin.simulation",
            "rocketlin.structures", "rocketlin.linsys", "rocketlin.frames", "rocketlin.units",
            "rocketlin.errors", "rocketlin.examples", "rocketlin.axes", "rocketlin.cli")  # fmt: skip

UNIT = re.compile(
    r"(\b(s|ms|rad|deg|degrees?|dB|Hz|m|kg|N|Pa|W|J|K|seconds?|radians?|metres?|meters?)\b"
    r"|rad/s|1/s|m/s|kg·m|kg m|N·m|1/s²|m/s²|\[.+\]|°|per cent|%|dimensionless|relative|fraction"
    r"|ratio|factor|multiple|count|number of|unitless|in ``?unit|the unit|same units?|units? of)",
    re.IGNORECASE,
)


def _public():
    seen = {}
    for name in PACKAGES:
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", ()):
            obj = getattr(mod, attr, None)
            if inspect.isfunction(obj) or inspect.isclass(obj):
                if getattr(obj, "__module__", "").startswith("rocketlin"):
                    seen.setdefault(f"{obj.__module__}.{obj.__qualname__}", obj)
    return seen


def _problems(obj) -> list[str]:
    if inspect.isclass(obj):
        if issubclass(obj, BaseException):
            return []
        doc = docscrape.ClassDoc(obj, config={"show_class_members": False})
        # dataclasses document their fields under Attributes (or Parameters)
        documented = {p.name for p in doc["Parameters"]} | {p.name for p in doc["Attributes"]}
        entries = list(doc["Parameters"]) + list(doc["Attributes"])
        try:
            sig = inspect.signature(obj)
        except (TypeError, ValueError):
            return []
    else:
        doc = docscrape.FunctionDoc(obj)
        documented = {p.name for p in doc["Parameters"]}
        entries = list(doc["Parameters"])
        sig = inspect.signature(obj)
    names = set()
    for e in entries:  # "a, b : float" documents both
        names |= {n.strip().lstrip("*") for n in e.name.split(",")}
    documented |= names
    out = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls") or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        if p.name.startswith("_"):
            continue
        if p.name not in documented:
            out.append(f"parameter {p.name!r} undocumented")
    for e in entries:
        if re.fullmatch(
            r"float( or None| or array_like|, optional)*", e.type.strip()
        ) and not UNIT.search(" ".join(e.desc) + " " + e.type):
            out.append(f"float parameter {e.name!r} without a unit")
    return out


PUBLIC = _public()


def test_the_walk_sees_the_main_entry_points():
    names = {k.rsplit(".", 1)[-1] for k in PUBLIC}
    assert {
        "load_vehicle",
        "tvc_loop",
        "stability_margins",
        "vehicle_margins",
        "write_report",
    } <= names
    assert len(PUBLIC) > 100


def test_parameters_documented_with_units():
    gaps = {name: _problems(obj) for name, obj in PUBLIC.items()}
    gaps = {name: p for name, p in gaps.items() if p}
    assert not gaps, "\n".join(f"{n}: {'; '.join(p)}" for n, p in sorted(gaps.items()))


def test_the_check_catches_an_undocumented_parameter_and_a_unitless_float():
    def f(omega: float, gain: float, extra: int = 0) -> None:
        """Doc.

        Parameters
        ----------
        omega : float
            Frequency, rad/s.
        gain : float
            The gain.
        """

    problems = _problems(f)
    assert "parameter 'extra' undocumented" in problems
    assert "float parameter 'gain' without a unit" in problems
    assert not any("omega" in p for p in problems)
