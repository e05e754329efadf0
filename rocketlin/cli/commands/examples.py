"""``rocketlin examples DIR``: copy the shipped example vehicles into a folder."""

from __future__ import annotations

import argparse
import sys

from .._common import EXIT_OK


def register(sub) -> None:
    """Add the ``examples`` sub-command."""
    p = sub.add_parser(
        "examples",
        help="copy the example vehicles (with mode files and dispersion specs) into a folder",
    )
    p.add_argument("directory", help="folder to copy into (created if missing)")
    p.add_argument("--overwrite", action="store_true", help="replace files that already exist")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Copy the examples and list the vehicle files written."""
    from ...examples import copy_examples

    for path in copy_examples(args.directory, overwrite=args.overwrite):
        sys.stdout.write(f"{path}\n")
    return EXIT_OK
