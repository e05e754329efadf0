"""Every public name of every module the API reference documents has a docstring.

The module list is the documentation's own (``docs/_ext/rocketlin_docs.py``), so a module added
to the API reference is checked too. The numpydoc sections and units of parameters are checked by
``tests/core/test_docstrings.py``.
"""

from __future__ import annotations

import importlib
import inspect
import sys
import typing
from pathlib import Path

import pytest
from numpydoc.docscrape import NumpyDocString

DOCS_EXT = Path(__file__).resolve().parents[2] / "docs" / "_ext"


def _docs_module():
    sys.path.insert(0, str(DOCS_EXT))
    try:
        return importlib.import_module("rocketlin_docs")
    finally:
        sys.path.remove(str(DOCS_EXT))


DOCS = _docs_module()


def _is_type_alias(obj) -> bool:
    return typing.get_origin(obj) is not None  # Literal[...] and friends: documented in prose


@pytest.mark.parametrize("module", [m for m, _ in DOCS.MODULES])
def test_every_public_name_has_a_docstring(module):
    mod = importlib.import_module(module)
    assert mod.__doc__ and mod.__doc__.strip(), f"{module} has no module docstring"
    undocumented = []
    for name in DOCS._public_names(mod):
        obj = getattr(mod, name)
        if DOCS._kind(obj) is None or _is_type_alias(obj):
            continue
        own = obj.__doc__ if inspect.isclass(obj) else inspect.getdoc(obj)
        if not own or not "".join(NumpyDocString(inspect.cleandoc(own))["Summary"]).strip():
            undocumented.append(name)  # no docstring, or no summary line before its sections
    assert undocumented == []


def test_every_public_module_is_in_the_api_reference():
    import pkgutil

    import rocketlin

    listed = {m for m, _ in DOCS.MODULES}
    public = {
        f"rocketlin.{info.name}"
        for info in pkgutil.iter_modules(rocketlin.__path__)
        if info.ispkg and not info.name.startswith("_")
    }
    assert public <= listed, sorted(public - listed)
