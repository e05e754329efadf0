"""The example vehicles shipped with rocketlin, and a copy of them for users to start from.

The files are the repository's ``vehicles/`` folder, installed as the data package
``rocketlin._vehicles``: ``quickstart.toml`` (SI, three slices) and ``heavy_launcher.toml``
(in-slinch-s, x aft, seven slices), each with its mode files, its dispersion specification and
the script that generated it.

Examples
--------
>>> from rocketlin.examples import example_names
>>> "quickstart" in example_names()
True
"""

from __future__ import annotations

import shutil
from importlib import resources
from pathlib import Path

from .errors import RocketlinError

__all__ = ["example_names", "copy_examples"]

_PACKAGE = "rocketlin._vehicles"


def _root() -> Path:
    """The installed example folder; in a source tree used without installing, ``vehicles/``."""
    try:
        return Path(str(resources.files(_PACKAGE)))
    except ModuleNotFoundError:
        source_tree = Path(__file__).resolve().parents[1] / "vehicles"
        if (source_tree / "quickstart.toml").is_file():
            return source_tree
        raise RocketlinError(
            f"the example vehicles ({_PACKAGE}) are not installed with this rocketlin"
        ) from None


def example_names() -> list[str]:
    """Names of the shipped example vehicles (file stems of their ``.toml`` files).

    Returns
    -------
    list of str
        Sorted names, e.g. ``'quickstart'``; dispersion specifications are not listed.
    """
    return sorted(
        p.stem for p in _root().glob("*.toml") if not p.name.endswith(".dispersions.toml")
    )


def copy_examples(destination: str | Path, *, overwrite: bool = False) -> list[Path]:
    """Copy every example vehicle, with its mode files and dispersion spec, into a folder.

    Parameters
    ----------
    destination : str or pathlib.Path
        Folder to write to; created if missing.
    overwrite : bool, optional
        Replace files that already exist (default False: refuse).

    Returns
    -------
    list of pathlib.Path
        The vehicle files written (one ``.toml`` per example).

    Raises
    ------
    RocketlinError
        If a file would be overwritten without ``overwrite``, or the folder cannot be written.
    """
    root = _root()
    dest = Path(destination)
    items = sorted(p for p in root.iterdir() if p.name not in ("__init__.py", "__pycache__"))
    clashes = [dest / p.name for p in items if (dest / p.name).exists()]
    if clashes and not overwrite:
        raise RocketlinError(
            f"{dest}: would overwrite {', '.join(str(c.name) for c in clashes)}; "
            "choose an empty folder or pass overwrite"
        )
    try:
        dest.mkdir(parents=True, exist_ok=True)
        for p in items:
            if p.is_dir():
                shutil.copytree(p, dest / p.name, dirs_exist_ok=True)
            else:
                shutil.copy2(p, dest / p.name)
    except OSError as exc:
        raise RocketlinError(f"{dest}: cannot write the examples ({exc.strerror})") from exc
    return [dest / f"{name}.toml" for name in example_names()]
