"""One schema: the loader reads exactly its keys, uses its defaults, and the format reference in
vehicles/README.md is generated from it; every TOML snippet of the README parses (and the
example vehicle loads)."""

from __future__ import annotations

import copy
import dataclasses
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rocketlin.errors import VehicleDataError
from rocketlin.frames import Frame
from rocketlin.vehicle import vehicle_from_dict
from rocketlin.vehicle.schema import SCHEMA, Derived, render_reference

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "vehicles" / "README.md"


def _readme() -> str:
    return README.read_text(encoding="utf-8")


def _toml_blocks() -> list[str]:
    return re.findall(r"^```toml\n(.*?)^```", _readme(), flags=re.S | re.M)


def test_readme_key_reference_is_generated_from_the_schema():
    text = _readme()
    block = text.split("<!-- schema:begin -->\n", 1)[1].split("<!-- schema:end -->", 1)[0]
    assert block == render_reference(), (
        "vehicles/README.md's key reference is stale: replace the text between the schema "
        "markers by rocketlin.vehicle.schema.render_reference()"
    )


def test_every_toml_snippet_in_the_readme_parses():
    blocks = _toml_blocks()
    assert len(blocks) >= 5
    for b in blocks:
        tomllib.loads(b)


def _example() -> dict:
    return tomllib.loads(_toml_blocks()[0])


def test_readme_example_loads_and_its_coefficient_slice_too():
    v = vehicle_from_dict(_example(), source="README example")
    assert v.slices[0].modes.count == 0 and v.controller.navigation == "ins"
    doc = _example()
    coef = next(tomllib.loads(b) for b in _toml_blocks() if "[slices.coefficients]" in b)
    doc["slices"] = coef["slices"]
    v = vehicle_from_dict(doc, source="README coefficient example")
    assert v.slices[0].form == "coefficients" and v.slices[0].modes.count == 2


# ----------------------------------------------------------------------------- misspellings
def test_unknown_key_names_the_closest_known_key():
    doc = _example()
    doc["controller"]["pitch"]["kpp"] = 1.0
    with pytest.raises(
        VehicleDataError, match=r"controller\.pitch: unknown key.*'kpp' \(did you mean 'kp'\?\)"
    ):
        vehicle_from_dict(doc, source="x.toml")


def test_misspelt_required_key_is_named_beside_the_missing_one():
    doc = _example()
    doc["engines"][0]["mas"] = doc["engines"][0].pop("mass")
    with pytest.raises(
        VehicleDataError,
        match=r"engines\[0\]\.mass: required key is missing; the table has \['mas'\]",
    ):
        vehicle_from_dict(doc, source="x.toml")


# ----------------------------------------------------------------------------- defaults
def _instances(doc: dict, path: str) -> list[tuple[str, dict]]:
    """(location, table) for every table of ``doc`` at schema path ``path``."""
    found = [("", doc)]
    for part in [p for p in path.split(".") if p] if path else []:
        nxt = []
        for where, tab in found:
            if part == "*":
                nxt += [(f"{where}.{k}", v) for k, v in tab.items() if isinstance(v, dict)]
                continue
            name, arr = part.removesuffix("[]"), part.endswith("[]")
            value = tab.get(name)
            if arr and isinstance(value, list):
                nxt += [(f"{where}.{name}[{i}]", v) for i, v in enumerate(value)]
            elif not arr and isinstance(value, dict):
                nxt.append((f"{where}.{name}", value))
        found = nxt
    return found


def _bases() -> list[tuple[dict, Path]]:
    ex = _example()
    ex["criteria"] = {}
    ex["frame"] = {"x": "forward"}
    quick = tomllib.loads((ROOT / "vehicles" / "quickstart.toml").read_text(encoding="utf-8"))
    return [(ex, ROOT), (quick, ROOT / "vehicles")]


def _defaulted_keys(doc: dict) -> list[tuple[str, str, str]]:
    """(schema path, location, key) of every key with a default, at every table instance."""
    out = []
    for path, keys in SCHEMA.items():
        for where, _ in _instances(doc, path):
            for k in keys:
                if k.constant_default or (isinstance(k.default, Derived) and k.default.same_as):
                    out.append((path, where, k.name))
    return out


def _same(a, b, where="vehicle"):
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        assert type(a) is type(b), where
        for f in dataclasses.fields(a):
            if f.compare:
                _same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, Mapping):
        assert list(a) == list(b), where
        for k in a:
            _same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, np.ndarray | list | tuple) and not isinstance(a, str):
        if isinstance(a, np.ndarray) or (len(a) and not dataclasses.is_dataclass(a[0])):
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=where)
        else:
            assert len(a) == len(b), where
            for i, (x, y) in enumerate(zip(a, b, strict=True)):
                _same(x, y, f"{where}[{i}]")
    elif isinstance(a, Frame):
        assert a == b, where
    else:
        assert a == b or (a != a and b != b), f"{where}: {a!r} != {b!r}"


@pytest.mark.parametrize("base", [0, 1])
@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_every_documented_default_is_what_the_loader_uses(base, data):
    """Omitting any set of optional keys gives the vehicle of writing them at their defaults."""
    doc, base_dir = _bases()[base]
    keys = _defaulted_keys(doc)
    chosen = data.draw(st.lists(st.sampled_from(keys), unique=True, max_size=12))
    omitted, explicit = copy.deepcopy(doc), copy.deepcopy(doc)
    for path, where, key in chosen:
        spec = {k.name: k for k in SCHEMA[path]}[key]
        tab_o = dict(_instances(omitted, path))[where]
        tab_e = dict(_instances(explicit, path))[where]
        if spec.constant_default:
            value = spec.default
        elif spec.default.same_as in tab_e:
            value = tab_e[spec.default.same_as]
        else:
            continue
        tab_o.pop(key, None)
        tab_e[key] = value
    try:
        va = vehicle_from_dict(omitted, source="v.toml", base_dir=base_dir)
    except VehicleDataError as exc:  # a default can make data inconsistent (I_eg = 0 < m_e·l_e²)
        with pytest.raises(VehicleDataError) as info:
            vehicle_from_dict(explicit, source="v.toml", base_dir=base_dir)
        assert str(info.value) == str(exc)
        return
    vb = vehicle_from_dict(explicit, source="v.toml", base_dir=base_dir)
    _same(va, vb)


def _optional_present(doc: dict) -> list[tuple[str, str, str]]:
    """(schema path, location, key) of every optional key the file gives, whatever its default
    (constant, derived, or "none"), except the conditionally required ones (their meaning says
    where they are required: a filter kind's parameters, the physical form's tables)."""
    return [
        (path, where, k.name)
        for path, keys in SCHEMA.items()
        for where, tab in _instances(doc, path)
        for k in keys
        if not k.required and "required" not in k.doc and k.name in tab
    ]


@pytest.mark.parametrize("base", [0, 1])
@settings(max_examples=20, deadline=None)
@given(data=st.data())
def test_every_documented_optional_key_can_be_omitted(base, data):
    """Omitting any set of the optional keys a file gives is never reported as a missing key
    and never escapes as anything but a VehicleDataError; omitted one at a time (the first
    draw), each still loads unless the data left behind contradicts itself, which the error
    says with the location."""
    doc, base_dir = _bases()[base]
    keys = _optional_present(doc)
    assert len(keys) > 20
    chosen = data.draw(st.lists(st.sampled_from(keys), unique=True, min_size=1, max_size=8))
    omitted = copy.deepcopy(doc)
    for path, where, key in chosen:
        table = dict(_instances(omitted, path)).get(where)
        if table is not None:
            table.pop(key, None)
    try:
        vehicle_from_dict(omitted, source="v.toml", base_dir=base_dir)
    except VehicleDataError as exc:
        assert "required key is missing" not in str(exc), (chosen, str(exc))
        assert "v.toml" in str(exc)


def test_each_optional_key_of_the_readme_example_can_be_omitted_alone():
    """One at a time, every optional key the README example gives can be left out (its default
    then applies); the only exceptions are keys whose default contradicts other data, listed
    here with the reason and the words the error must say."""
    doc, base_dir = _bases()[0]
    contradicting = {
        # m_e·l_e² > 0 with the default I_eg = 0 (the loader's consistency check)
        ("engines[]", "inertia_gimbal"): "below m_e·l_e²",
        # kvel ≠ 0 reads the navigation sensor the default (none) removes
        ("controller", "navigation"): "read the navigation sensor",
        # the default "none" while other tables name them
        ("", "tanks"): "no tank called 'lox'",
        ("", "sensors"): "no sensor called",
        # one of a group is needed: the error names the alternatives
        ("slices[].mass", "inertia"): "or inertia_pitch",
        ("slices[].aero", "cn_alpha"): "give n_alpha",
        ("slices[].aero", "ref_area"): "give n_alpha",
        ("slices[].slosh.*", "frequency_hz"): "give exactly one of frequency_hz",
    }
    unexpected, seen = [], set()
    for path, where, key in _optional_present(doc):
        omitted = copy.deepcopy(doc)
        dict(_instances(omitted, path))[where].pop(key)
        try:
            vehicle_from_dict(omitted, source="v.toml", base_dir=base_dir)
        except VehicleDataError as exc:
            words = contradicting.get((path, key))
            if words is None or words not in str(exc):
                unexpected.append((where, key, str(exc)))
            seen.add((path, key))
    assert not unexpected
    assert seen == set(contradicting)  # each listed exception is real


def test_the_loader_reads_only_schema_keys_and_defaults_are_not_redefined():
    """The reader refuses undeclared keys and loader defaults that differ from the schema's:
    loading both example vehicles and the README example exercises every table."""
    for doc, base_dir in _bases():
        vehicle_from_dict(doc, source="v.toml", base_dir=base_dir)
    src = (ROOT / "rocketlin" / "vehicle" / "loader.py").read_text(encoding="utf-8")
    # no constant default repeated in the loader: every default= is None or a computed value
    for m in re.finditer(r"default=([^,)\n]+)", src):
        assert m.group(1).strip() in {"None", "i_yy", "self.default_damping"}, m.group(0)
