"""The ``rocketlin`` command.

Each sub-command lives in its own module of :mod:`rocketlin.cli.commands` and defines
``register(subparsers)``, which adds its parser and sets ``func`` (returning an exit code).
Exit codes: 0 success (all criteria met), 1 criteria violated, 2 bad input.
"""

from __future__ import annotations

import argparse
import importlib
import io
import os
import pkgutil
import re
import sys
from collections.abc import Sequence
from pathlib import Path

from .. import __version__
from ..errors import ModelError, RocketlinError, VehicleDataError
from . import commands
from ._common import EXIT_BAD_INPUT, EXIT_CRITERIA, EXIT_OK

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_CRITERIA", "EXIT_BAD_INPUT"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``rocketlin`` command, with every sub-command registered."""
    parser = argparse.ArgumentParser(
        prog="rocketlin",
        description="Linear stability analysis and TVC design of flexible launch vehicles.",
        epilog="Exit codes: 0 success / criteria met, 1 criteria violated, 2 bad input.",
    )
    parser.register("action", "parsers", _PlainParsers)
    parser.add_argument("--version", action="version", version=f"rocketlin {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if not info.name.startswith("_"):
            importlib.import_module(f"{commands.__name__}.{info.name}").register(sub)
    return parser


def plain_help(text: str | None) -> str | None:
    """Help text without reStructuredText markup: ````x```` and ```x``` become ``x``."""
    if text is None:
        return None
    text = re.sub(r"``([^`]+)``", r"\1", text)
    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"\1", text)
    return re.sub(r"`([^`]+)`", r"\1", text)


class _PlainParsers(argparse._SubParsersAction):
    """Sub-parsers whose help and description are shown without RST markup."""

    def add_parser(self, name, **kwargs):
        for key in ("help", "description", "epilog"):
            if key in kwargs:
                kwargs[key] = plain_help(kwargs[key])
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        parser = super().add_parser(name, **kwargs)
        parser.register("action", "parsers", _PlainParsers)
        return parser


def _naming_the_file(exc: RocketlinError, args) -> str:
    """The error's text, led by the vehicle file when the error is about the vehicle's data or
    model (not an output, a selection or a store) and its text does not name the file."""
    text = str(exc)
    source = getattr(args, "vehicle", None)
    if (
        isinstance(exc, VehicleDataError | ModelError)
        and source
        and str(source) not in text
        and Path(str(source)).name not in text
    ):
        return f"{source}: {text}"
    return text


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    A rocketlin error (bad input) or an output that cannot be written prints one line and gives
    exit code 2; a closed output pipe (``rocketlin margins … | head``) ends quietly.

    Parameters
    ----------
    argv : sequence of str or None
        Command-line arguments without the program name (None: ``sys.argv[1:]``).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except RocketlinError as exc:
        sys.stderr.write(f"rocketlin: error: {_naming_the_file(exc, args)}\n")
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # the reader went away: stop quietly (and keep Python from complaining at exit)
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError, io.UnsupportedOperation):
            pass
        return EXIT_OK
    except OSError as exc:
        where = f" {exc.filename!s}" if exc.filename else ""
        sys.stderr.write(f"rocketlin: error: cannot write{where}: {exc.strerror or exc}\n")
        return EXIT_BAD_INPUT
