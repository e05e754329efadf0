"""Local Sphinx extension: the pages generated from the package itself.

* ``api/`` — one page per public module of rocketlin, documenting every name of its
  ``__all__`` (an object exported from several modules is documented once, where it is first
  listed, and linked from the others);
* ``cli.md`` — the help text of every ``rocketlin`` sub-command, from the argparse parser;
* ``tutorials/`` — the repository's notebooks (``notebooks/*.ipynb``), copied in to be rendered;
* offline intersphinx inventories for Python, numpy, scipy and python-control, built from the
  installed packages with the page addresses of their published documentation (used only when
  the published inventories cannot be fetched).
"""

from __future__ import annotations

import builtins
import importlib
import inspect
import shutil
import zlib
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1]
REPO = DOCS.parent

#: Public modules in reading order: data → model → loop → analysis → design → outputs.
MODULES = [
    ("rocketlin", "Top-level names"),
    ("rocketlin.vehicle", "Vehicle data"),
    ("rocketlin.structures", "Beam FEM"),
    ("rocketlin.plant", "Plant model builder"),
    ("rocketlin.blocks", "Blocks: actuators, sensors, delays, filters, control laws"),
    ("rocketlin.loops", "Loop assembly and breaking"),
    ("rocketlin.analysis", "Frequency response, margins and the stability certificate"),
    ("rocketlin.design", "Design and scheduling"),
    ("rocketlin.dispersions", "Dispersions"),
    ("rocketlin.simulation", "Time-domain simulation"),
    ("rocketlin.plot", "Figures"),
    ("rocketlin.report", "Reports and baselines"),
    ("rocketlin.cli", "Command line (Python entry points)"),
    ("rocketlin.linsys", "Named linear systems"),
    ("rocketlin.units", "Units"),
    ("rocketlin.frames", "Frames"),
    ("rocketlin.axes", "Control axes"),
    ("rocketlin.errors", "Errors"),
    ("rocketlin.examples", "Example vehicles"),
]


def _kind(obj) -> str | None:
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if inspect.isfunction(obj) or inspect.isbuiltin(obj):
        return "function"
    if callable(obj):
        return "function"
    return None


def _public_names(module) -> list[str]:
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    return [n for n in names if not n.startswith("__")]


def write_api_pages() -> None:
    """Write ``docs/api/*.md``; objects are documented once (first module listing them)."""
    out = DOCS / "api"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    documented: dict[int, str] = {}
    # The top-level page only links: every name there lives in a sub-module documented later.
    order = MODULES[1:] + MODULES[:1]
    pages: dict[str, str] = {}
    for modname, title in order:
        module = importlib.import_module(modname)
        lines = [f"# `{modname}` — {title}", "", "```{eval-rst}", f".. automodule:: {modname}"]
        lines += ["   :no-members:", "", ".. currentmodule:: " + modname, ""]
        refs: list[str] = []
        for name in _public_names(module):
            obj = getattr(module, name)
            kind = _kind(obj)
            if kind is None:
                continue
            key = id(obj)
            if key in documented:
                refs.append(f"* `{name}` — see {{py:obj}}`{documented[key]}`")
                continue
            documented[key] = f"{modname}.{name}"
            directive = {"class": "autoclass", "exception": "autoexception"}.get(
                kind, "autofunction"
            )
            lines.append(f".. {directive}:: {name}")
            if kind == "class":
                lines += ["   :members:", "   :no-inherited-members:"]
            lines.append("")
        lines.append("```")
        if refs:
            lines += ["", "Also available here (documented where they are defined):", ""] + refs
        pages[modname] = "\n".join(lines) + "\n"
    toc = ["# API reference", "", "Every public name, by module, as listed in its `__all__`.", ""]
    toc += ["```{toctree}", ":maxdepth: 1", ""]
    for modname, _ in MODULES:
        (out / f"{modname}.md").write_text(pages[modname], encoding="utf-8")
        toc.append(modname)
    toc.append("```")
    (out / "index.md").write_text("\n".join(toc) + "\n", encoding="utf-8")


def write_cli_page() -> None:
    """Write ``docs/cli.md`` from the argparse parser (``rocketlin --help`` and each command)."""
    from rocketlin.cli import build_parser

    parser = build_parser()
    sub_action = next(
        a for a in parser._actions if isinstance(getattr(a, "choices", None), dict) and a.choices
    )
    lines = [
        "# Command line reference",
        "",
        "Generated from the `rocketlin` argument parser at documentation build time.",
        "Exit codes: 0 success (criteria met), 1 criteria violated, 2 bad input.",
        "",
        "```text",
        parser.format_help().rstrip(),
        "```",
        "",
    ]
    for name, sub in sorted(sub_action.choices.items()):
        lines += [f"## `rocketlin {name}`", "", "```text", sub.format_help().rstrip(), "```", ""]
    (DOCS / "cli.md").write_text("\n".join(lines), encoding="utf-8")


def copy_notebooks() -> None:
    """Copy ``notebooks/*.ipynb`` into ``docs/tutorials/`` (rendered, not executed)."""
    out = DOCS / "tutorials"
    out.mkdir(exist_ok=True)
    for old in out.glob("*.ipynb"):
        old.unlink()
    names = []
    for nb in sorted((REPO / "notebooks").glob("*.ipynb")):
        shutil.copy2(nb, out / nb.name)
        names.append(nb.stem)
    toc = [
        "# Tutorials",
        "",
        "The notebooks of the repository's `notebooks/` folder (the test suite runs every one of",
        "them; open them in Jupyter to see their figures and outputs).",
        "",
        "```{toctree}",
        ":maxdepth: 1",
        "",
        *names,
        "```",
    ]
    (out / "index.md").write_text("\n".join(toc) + "\n", encoding="utf-8")


# --- offline intersphinx inventories ---------------------------------------------------------


def _write_inventory(path: Path, project: str, version: str, entries: list[str]) -> None:
    header = (
        "# Sphinx inventory version 2\n"
        f"# Project: {project}\n# Version: {version}\n"
        "# The remainder of this file is compressed using zlib.\n"
    ).encode()
    body = zlib.compress(("\n".join(sorted(set(entries))) + "\n").encode())
    path.write_bytes(header + body)


def _module_entries(modname: str, uri_of) -> list[str]:
    try:
        module = importlib.import_module(modname)
    except ImportError:
        return []
    entries = []
    for name in dir(module):
        if name.startswith("_"):
            continue
        obj = getattr(module, name, None)
        kind = _kind(obj)
        if kind is None:
            continue
        role = "class" if kind in ("class", "exception") else "function"
        full = f"{modname}.{name}"
        entries.append(f"{full} py:{role} 1 {uri_of(full)} -")
    entries.append(f"{modname} py:module 1 {uri_of(modname)} -")
    return entries


def write_offline_inventories() -> None:
    """Inventories for numpy, scipy, python-control and Python, from the installed packages."""
    import control
    import numpy
    import scipy

    out = DOCS / "_build" / "inventories"
    out.mkdir(parents=True, exist_ok=True)
    np_entries: list[str] = []
    for mod in ("numpy", "numpy.linalg", "numpy.fft", "numpy.random"):
        np_entries += _module_entries(mod, lambda f: f"reference/generated/{f}.html")
    _write_inventory(out / "numpy.inv", "NumPy", numpy.__version__, np_entries)
    sp_entries: list[str] = []
    for sub in ("linalg", "signal", "integrate", "optimize", "interpolate", "sparse", "stats"):
        sp_entries += _module_entries(f"scipy.{sub}", lambda f: f"reference/generated/{f}.html")
    _write_inventory(out / "scipy.inv", "SciPy", scipy.__version__, sp_entries)
    ct_entries = _module_entries("control", lambda f: f"generated/{f}.html")
    _write_inventory(
        out / "control.inv", "Python Control Systems Library", control.__version__, ct_entries
    )
    py_entries = []
    for name in dir(builtins):
        obj = getattr(builtins, name)
        if name.startswith("_") or _kind(obj) is None:
            continue
        page = (
            "exceptions" if inspect.isclass(obj) and issubclass(obj, BaseException) else "functions"
        )
        role = (
            "exception"
            if page == "exceptions"
            else ("class" if inspect.isclass(obj) else "function")
        )
        py_entries.append(f"{name} py:{role} 1 library/{page}.html#{name} -")
    for mod in ("pathlib", "dataclasses", "collections.abc", "typing", "os"):
        py_entries += _module_entries(mod, lambda f, m=mod: f"library/{m}.html#{f}")
    _write_inventory(out / "python.inv", "Python", "3", py_entries)


def _generate(app, config) -> None:
    write_offline_inventories()
    write_api_pages()
    write_cli_page()
    copy_notebooks()


def setup(app):
    """Register the generators (they run before any page is read)."""
    app.connect("config-inited", _generate)
    app.connect("autodoc-process-docstring", _process_docstring, priority=400)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}


# --- docstrings written in plain mathematical notation ----------------------------------------


def escape_bars(lines: list[str]) -> None:
    """Escape ``|`` in prose lines of a docstring, in place.

    rocketlin's docstrings write magnitudes as ``|L|``, which reStructuredText would read as a
    substitution reference. Literal blocks (after ``::``) and grid-table rows are left alone.
    """
    literal_indent: int | None = None
    pending_literal = False
    for k, line in enumerate(lines):
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        if literal_indent is not None:
            if stripped and indent <= literal_indent:
                literal_indent = None
            else:
                continue
        if pending_literal and stripped:
            pending_literal = False
        grid_row = (stripped.startswith("|") and stripped.endswith("|") and len(stripped) > 2) or (
            stripped.startswith("+") and ("-+" in stripped or "=+" in stripped)
        )
        if "|" in line and not grid_row:
            parts = line.split("``")
            for i in range(0, len(parts), 2):  # outside inline literals only
                parts[i] = parts[i].replace("\\|", "|").replace("|", "\\|")
            lines[k] = "``".join(parts)
        if stripped.endswith("::"):
            literal_indent = indent
            pending_literal = True


def _process_docstring(app, what, name, obj, options, lines) -> None:
    escape_bars(lines)
