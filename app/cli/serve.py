"""``python -m app serve``: the browser app (also what a bare ``python -m app`` runs)."""

from __future__ import annotations

import argparse

from app.cli.common import Checked, add_design, check_port_free, design_from_args, port_number

NAME = "serve"
HELP = "start the browser app (the default)"


def register(sub) -> argparse.ArgumentParser:
    sp = add_design(sub.add_parser(NAME, help=HELP))
    sp.add_argument("--host", default="127.0.0.1", help="interface to bind (default 127.0.0.1)")
    sp.add_argument(
        "--port", action=Checked, convert=port_number, default=8080, help="port, 1-65535 (8080)"
    )
    return sp


def run(args: argparse.Namespace) -> None:
    check_port_free(args.host, args.port)  # before viser, which would walk on to a free port
    from app.ui.server import serve  # viser: only when the app is started

    serve(design_from_args(args), host=args.host, port=args.port)
