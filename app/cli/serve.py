"""``python -m app serve``: the browser app (also what a bare ``python -m app`` runs)."""

from __future__ import annotations

import argparse

from app.cli.common import Checked, add_design, check_port_free, design_from_args, port_number
from app.ui.access_key import checked_key

NAME = "serve"
HELP = "start the browser app (the default)"


def register(sub) -> argparse.ArgumentParser:
    sp = add_design(sub.add_parser(NAME, help=HELP))
    sp.add_argument("--host", default="127.0.0.1", help="interface to bind (default 127.0.0.1)")
    sp.add_argument(
        "--port", action=Checked, convert=port_number, default=8080, help="port, 1-65535 (8080)"
    )
    sp.add_argument(
        "--key",
        metavar="KEY",
        help="access key of the presenter's page (?key=KEY), the only page that edits; other "
        "pages follow read-only. A --host other than 127.0.0.1, localhost or ::1 always has one: "
        "a new key is printed when none is given",
    )
    return sp


def run(args: argparse.Namespace) -> None:
    key = None if args.key is None else checked_key(args.key)
    check_port_free(args.host, args.port)  # before viser, which would walk on to a free port
    from app.ui.server import serve  # viser: only when the app is started

    serve(design_from_args(args), host=args.host, port=args.port, key=key)
