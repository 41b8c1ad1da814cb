"""``python -m app [COMMAND]``: the parser built from app.cli.commands, one dispatch, and the
errors a user sees as one line. Without a command it starts the browser app."""

from __future__ import annotations

import argparse
import contextlib
import sys
import warnings
from collections.abc import Sequence

from app.cli.commands import COMMANDS, DEFAULT
from app.cli.common import Parser
from app.core.errors import ExoProtoError


def build_parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="python -m app",
        description="ExoProto: virtual prototype of the Bilancia & Berselli (2021) exoskeleton.",
    )
    sub = p.add_subparsers(dest="command")
    for command in COMMANDS:
        command.register(sub).set_defaults(run=command.run)
    return p


@contextlib.contextmanager
def _warnings_as_lines():
    """A warning the model gives (angles or speeds that look like degrees, times that look like
    milliseconds) reaches the terminal as one ``warning: ...`` line on stderr."""
    shown = warnings.showwarning

    def line(message, category, filename, lineno, file=None, source=None):
        print(f"warning: {message}", file=sys.stderr)

    warnings.showwarning = line
    try:
        yield
    finally:
        warnings.showwarning = shown


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or (argv[0].startswith("-") and argv[0] not in ("-h", "--help")):
        argv = [DEFAULT.NAME, *argv]  # bare `python -m app [--design F ...]` starts the app
    try:
        args = parser.parse_args(argv)  # a flag's own check (common.CountedValues) refuses here
        with _warnings_as_lines():
            status = args.run(args)
    except ExoProtoError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head`: not an error (an OSError, so first)
        import os

        # Python's documented recipe: point stdout at devnull so the exit flush stays quiet
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # a folder that does not exist, a file that cannot be written
        where = f" {exc.filename}" if exc.filename else ""
        print(f"error: cannot use{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    return 0 if status is None else status


if __name__ == "__main__":
    sys.exit(main())
