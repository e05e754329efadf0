"""Value objects: ``==`` between equal copies is True, unequal False (never an ambiguous-truth
error from an array field); compact reprs (issue 21)."""

from __future__ import annotations

import collections.abc as cabc
import copy
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from rocketlin._frozen import values_equal

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def graph():
    """One instance of every dataclass type reachable from a vehicle, its results and a response."""
    from rocketlin import load_vehicle, vehicle_margins
    from rocketlin.report.views import loop_view

    v = load_vehicle(ROOT / "vehicles" / "quickstart.toml")
    rs = vehicle_margins(v, slices=["max-q"])
    seen, stack, ids = {}, [v, *rs, loop_view(rs[0]).response], set()
    while stack:
        o = stack.pop()
        if id(o) in ids:
            continue
        ids.add(id(o))
        if dataclasses.is_dataclass(o) and not isinstance(o, type):
            seen.setdefault(type(o), o)
            stack.extend(getattr(o, f.name) for f in dataclasses.fields(o))
        elif isinstance(o, list | tuple):
            stack.extend(o)
        elif isinstance(o, cabc.Mapping):
            stack.extend(o.values())
    return seen


def test_the_graph_holds_the_objects_users_meet(graph):
    names = {t.__name__ for t in graph}
    for expected in ("Vehicle", "TimeSlice", "ModeSet", "LinearSystem", "PlantModel", "TVCLoop",
                     "MarginReport", "SliceMargins", "FrequencyResponse", "StabilityCertificate"):  # fmt: skip
        assert expected in names


def test_equal_copies_compare_equal(graph):
    for t, obj in graph.items():
        assert copy.deepcopy(obj) == obj, t.__name__


def _perturbed(obj):
    """A copy with one array element (or one float) changed, or None when there is none."""
    for f in dataclasses.fields(obj):
        if not f.compare:
            continue
        val = getattr(obj, f.name)
        if isinstance(val, np.ndarray) and val.size and val.dtype.kind in "fc":
            new = np.array(val, copy=True)
            new.flat[0] = new.flat[0] + 1.0 if np.isfinite(new.flat[0]) else 0.0
            return dataclasses.replace(obj, **{f.name: new}) if f.init else None
        if isinstance(val, float) and f.init:
            return dataclasses.replace(obj, **{f.name: val + 1.0})
    return None


def test_unequal_copies_compare_unequal(graph):
    checked = 0
    for t, obj in graph.items():
        try:
            other = _perturbed(obj)
        except Exception:  # a validating constructor refuses the change: nothing to compare
            continue
        if other is None:
            continue
        assert (other == obj) is False, t.__name__
        checked += 1
    assert checked >= 8


def test_linear_system_equality_and_repr():
    from rocketlin import LinearSystem

    a = LinearSystem(np.diag([-1.0, -2.0]), np.ones((2, 1)), np.ones((1, 2)), np.zeros((1, 1)),
                     ("x1", "x2"), ("u",), ("y",), name="G")  # fmt: skip
    b = copy.deepcopy(a)
    assert a == b and not (a != b)
    c = LinearSystem(np.diag([-1.0, -3.0]), a.B, a.C, a.D, a.states, a.inputs, a.outputs, name="G")
    assert a != c
    assert (a == "G") is False


def test_reprs_are_compact(graph):
    for t, obj in graph.items():
        text = repr(obj)
        assert "\n" not in text or t.__name__ in ("Criteria",), t.__name__
        assert len(text) < 4000, (t.__name__, len(text))


def test_values_equal_treats_nan_as_equal_and_shapes_strictly():
    assert values_equal(np.array([1.0, np.nan]), np.array([1.0, np.nan]))
    assert not values_equal(np.zeros(2), np.zeros((2, 1)))
    assert not values_equal((1.0, np.zeros(2)), (1.0, np.ones(2)))


# ------------------------------------------------------------------ every public dataclass
PACKAGES = ("rocketlin", "rocketlin.analysis", "rocketlin.loops", "rocketlin.plant",
            "rocketlin.vehicle", "rocketlin.blocks", "rocketlin.report", "rocketlin.plot",
            "rocketlin.design", "rocketlin.dispersions", "rocketlin.simulation",
            "rocketlin.structures", "rocketlin.linsys", "rocketlin.frames")  # fmt: skip

# Work objects compared by identity (``eq=False``) on purpose: caches of factorisations and
# design-loop state, never results a user compares.
IDENTITY_OBJECTS = {"PreparedLoop", "LoopChannels", "DesignPoint"}


def _public_dataclasses():
    import importlib

    out = {}
    for name in PACKAGES:
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", ()):
            obj = getattr(mod, attr, None)
            if isinstance(obj, type) and dataclasses.is_dataclass(obj):
                out.setdefault(f"{obj.__module__}.{obj.__qualname__}", obj)
    return out


def _is_value_object(cls) -> bool:
    return cls.__eq__.__qualname__.startswith("value_object")


def test_every_public_dataclass_is_a_value_object():
    classes = _public_dataclasses()
    assert len(classes) > 100
    plain = sorted(k for k, c in classes.items() if not _is_value_object(c))
    assert sorted(k.rsplit(".", 1)[-1] for k in plain) == sorted(IDENTITY_OBJECTS)


def test_defaulted_public_dataclasses_compare_by_value():
    """Options and other classes constructible from defaults: a copy is equal, a copy with one
    field changed is not."""
    built = 0
    for key, cls in _public_dataclasses().items():
        if key.rsplit(".", 1)[-1] in IDENTITY_OBJECTS:
            continue
        try:
            obj = cls()
        except Exception:  # required fields: covered by the graph test
            continue
        built += 1
        assert copy.deepcopy(obj) == obj, key
        assert not (copy.deepcopy(obj) != obj), key
        for f in dataclasses.fields(obj):
            val = getattr(obj, f.name)
            if f.compare and f.init and type(val) in (int, float) and not isinstance(val, bool):
                try:
                    other = dataclasses.replace(obj, **{f.name: val + 1})
                except Exception:
                    continue
                assert (other == obj) is False, (key, f.name)
                break
    assert built >= 10


def test_html_reprs_are_tables_without_matrices(graph):
    for t, obj in graph.items():
        text = obj._repr_html_()
        assert text.startswith("<table>") and text.endswith("</table>"), t.__name__
        assert "\n" not in text and len(text) < 20_000, (t.__name__, len(text))


def test_linear_system_repr_and_html_name_the_signals_not_the_numbers():
    from rocketlin import LinearSystem

    a = np.full((30, 30), 0.123456789) - 50 * np.eye(30)
    sys_ = LinearSystem(a, np.ones((30, 1)), np.ones((2, 30)), np.zeros((2, 1)),
                        tuple(f"x{i}" for i in range(30)), ("u",), ("y1", "y2"), name="G")  # fmt: skip
    for text in (repr(sys_), sys_._repr_html_()):
        assert "0.1234" not in text and "30" in text and "y2" in text
        assert len(text) < 600
    assert "<th" in sys_._repr_html_() and "continuous" in sys_._repr_html_()


def test_margin_results_show_verdicts_in_html_and_a_one_line_repr(graph):
    from rocketlin.analysis import MarginReport, SliceMargins

    res = graph[SliceMargins]
    html = res._repr_html_()
    for v in res.report.verdicts:
        assert f'<td style="text-align:left">{v.name}</td>' in html
    assert "passes" in html or "FAILS" in html
    for obj in (res, graph[MarginReport]):
        text = repr(obj)
        assert "\n" not in text and len(text) < 300
        assert "GM [" in text and "PM [" in text


def test_html_table_escapes_cells():
    from rocketlin._frozen import html_table

    text = html_table("a<b", [("x", "<script>")], header=("k", "v"))
    assert "<script>" not in text and "&lt;script&gt;" in text and "a&lt;b" in text


def test_vehicle_and_mode_set_summaries(graph):
    from rocketlin.vehicle.model import ModeSet, Vehicle

    v = graph[Vehicle]
    text = repr(v)
    assert text.startswith(f"Vehicle({v.name!r}: ") and f"{len(v.slices)} slices" in text
    assert "\n" not in text and len(text) < 300
    html = v._repr_html_()
    assert html.count("<tr>") == 1 + len(v.slices)  # header + one row per slice
    modes = next(s.modes for s in v.slices if s.modes.count)
    text = repr(modes)
    assert f"{modes.count} modes" in text and modes.labels[0] in text and "array" not in text
    html = modes._repr_html_()
    assert html.count("<tr>") == 1 + modes.count and "f [Hz]" in html
    f_hz = modes.frequencies[0] / (2 * np.pi)
    assert f"{f_hz:.4g}" in html  # Hz column is ω/2π
    assert isinstance(modes, ModeSet)
