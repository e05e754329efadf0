"""Sphinx configuration of the rocketlin documentation.

Build: ``python -m sphinx -W --keep-going -b html docs docs/_build/html`` (install the ``docs``
extra first). The API reference, the CLI reference and the tutorial pages are generated at build
time by ``docs/_ext/rocketlin_docs.py`` from the package itself (``__all__``, the argparse parser,
the notebooks), so they cannot drift from the code.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))
sys.path.insert(0, str(HERE.parent))

import rocketlin  # noqa: E402

project = "rocketlin"
author = "rocketlin developers"
copyright = "2026, rocketlin developers"
release = rocketlin.__version__
version = release

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "rocketlin_docs",
]

source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "_ext", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints"]

myst_enable_extensions = ["dollarmath", "amsmath", "deflist", "colon_fence"]
myst_heading_anchors = 3
# Notebooks are executed by the test suite (tests/notebooks); the docs render them as tutorials.
nb_execution_mode = "off"

autodoc_typehints = "none"  # numpydoc sections carry the types, with their units
autodoc_member_order = "bysource"
autodoc_default_options = {"members": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# Intersphinx: the published inventories first; offline (CI has no route to the documentation
# hosts) the build falls back to inventories generated from the installed packages by
# rocketlin_docs.write_offline_inventories, which use the same page addresses.
OFFLINE_INV = HERE / "_build" / "inventories"
intersphinx_mapping = {
    "python": ("https://docs.python.org/3", (None, str(OFFLINE_INV / "python.inv"))),
    "numpy": ("https://numpy.org/doc/stable", (None, str(OFFLINE_INV / "numpy.inv"))),
    "scipy": (
        "https://docs.scipy.org/doc/scipy",
        (None, str(OFFLINE_INV / "scipy.inv")),
    ),
    "control": (
        "https://python-control.readthedocs.io/en/stable",
        (None, str(OFFLINE_INV / "control.inv")),
    ),
}
intersphinx_timeout = 3

html_theme = "alabaster"
html_title = f"rocketlin {release}"
html_static_path: list[str] = []
html_theme_options = {
    "description": "Linear stability analysis and TVC design of flexible launch vehicles",
    "fixed_sidebar": True,
    "page_width": "1180px",
    "sidebar_width": "260px",
}
nitpicky = False
# The format reference shows placeholders such as [stations.<name>] inside its TOML examples.
suppress_warnings = ["misc.highlighting_failure"]
