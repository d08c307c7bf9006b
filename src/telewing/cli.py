"""The ``telewing`` command line: argument parsing and dispatch only, no numerics.

Each subcommand lives in :mod:`telewing.commands` as a module with ``register(subparsers)``
(adds its parser and sets ``func``) and a ``run(args) -> int`` exit code.

Diagnostics go through :mod:`logging` (one logger per module, ``telewing.<module>``): by default
only warnings reach stderr; ``-v`` / ``--verbose`` (before or after the command) shows the
debug lines too — factorizations, condensation, active-set iterations, the fast path's choices,
swarm iterations, cache hits. The commands' own progress lines are printed either way.
"""

from __future__ import annotations

import argparse
import logging
import sys

from . import __version__
from .commands import contact, flutter, identify, init, mesh, run, verify

#: Subcommand modules, in the order ``--help`` lists them.
COMMANDS = (run, init, verify, mesh, contact, identify, flutter)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="telewing",
        description=(
            "Flutter boundaries of telescopic morphing wings by rod-element contact equivalence."
        ),
    )
    parser.add_argument("--version", action="version", version=f"telewing {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true",
                        help="show diagnostic (debug) messages on stderr")
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND")
    for module in COMMANDS:
        module.register(subparsers)
    for sub in subparsers.choices.values():  # also accepted after the command
        sub.add_argument("-v", "--verbose", action="store_true", default=argparse.SUPPRESS,
                         help="show diagnostic (debug) messages on stderr")
    return parser


def configure_logging(verbose: bool) -> None:
    """Diagnostics of every ``telewing.*`` logger to stderr: debug and up with ``verbose``,
    warnings and up otherwise. Other libraries' loggers are left alone."""
    logger = logging.getLogger("telewing")
    logger.setLevel(logging.DEBUG if verbose else logging.WARNING)
    if not any(getattr(h, "_telewing_cli", False) for h in logger.handlers):
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(name)s: %(message)s"))
        handler._telewing_cli = True
        logger.addHandler(handler)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    configure_logging(getattr(args, "verbose", False))
    if not hasattr(args, "func"):
        parser.print_help()
        return 0
    try:
        return int(args.func(args))
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
