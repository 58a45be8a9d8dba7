"""The ``exleaf`` command line.

Each sub-command lives in its own module under :mod:`exleaf.commands` with a
``register(subparsers)`` function that adds its parser and sets ``func``.  A user mistake
(:class:`~exleaf.errors.ExleafError`) becomes one line on stderr and exit status 2; a
warning (:class:`~exleaf.errors.ExleafWarning`) becomes one ``exleaf: warning: ...`` line.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys
import warnings

from . import __version__
from .errors import ExleafError, ExleafWarning

#: Sub-command modules, in the order ``exleaf --help`` lists them.
COMMANDS = ("identify", "envelope", "simulate", "studies", "rig", "train", "bench", "campaign")
#: Options whose value may start with a minus sign (``--layout -0.5,0.4``): argparse would take
#: such a value for an option, so :func:`main` glues it on (``--layout=-0.5,0.4``).
SIGNED_VALUE_OPTIONS = ("--layout",)
_SIGNED = re.compile(r"^-\.?\d")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="exleaf", description="Leaf-spring models and validation studies for Exudyn.")
    parser.add_argument("--version", action="version", version=f"exleaf {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"exleaf.commands.{name}")
        except ModuleNotFoundError as e:
            if e.name == f"exleaf.commands.{name}":
                continue  # command not built yet
            raise
        module.register(sub)
    return parser


def glue_signed_values(argv: list[str]) -> list[str]:
    """``["--layout", "-0.5,0.4"]`` -> ``["--layout=-0.5,0.4"]`` for :data:`SIGNED_VALUE_OPTIONS`."""
    out, i = [], 0
    while i < len(argv):
        if argv[i] in SIGNED_VALUE_OPTIONS and i + 1 < len(argv) and _SIGNED.match(argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


#: Exit status after the reader of stdout went away (128 + SIGPIPE, as a shell reports it).
BROKEN_PIPE_STATUS = 141


def quiet_broken_pipe() -> int:
    """stdout's reader closed the pipe (``exleaf studies --list | head -3``): point stdout at
    the null device, so the interpreter's last flush raises nothing, and give
    :data:`BROKEN_PIPE_STATUS`."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # stdout without a file descriptor (tests)
        pass
    return BROKEN_PIPE_STATUS


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(glue_signed_values(list(sys.argv[1:] if argv is None else argv)))
    with warnings.catch_warnings():
        default_show = warnings.showwarning

        def show(message, category, filename, lineno, file=None, line=None):
            if issubclass(category, ExleafWarning):
                print(f"exleaf: warning: {message}", file=sys.stderr)
            else:
                default_show(message, category, filename, lineno, file, line)

        warnings.simplefilter("always", ExleafWarning)
        warnings.showwarning = show
        try:
            result = args.func(args)
            sys.stdout.flush()  # a closed pipe (exleaf ... | head) shows here, not at exit
        except BrokenPipeError:
            return quiet_broken_pipe()
        except ExleafError as e:
            print(f"exleaf: error: {e}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print("exleaf: interrupted", file=sys.stderr)
            return 130
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())
