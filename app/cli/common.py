"""What the commands share: the design every command works on (``--design``, ``--preset``,
``--springs``), the pose and task flags, the one-line error, a progress bar.

Each ``add_*`` adds its flags to a subparser (and returns it, so that calls can be chained).
Units on the command line are the designer's: degrees, mm, N*mm, N/mm.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from app.core.errors import ExoProtoError, InputError
from app.design.design import Design


class CliError(ExoProtoError):
    """A bad command-line argument: printed as one line, exit status 2."""


def add_design(sp: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """``--design F``, ``--preset NAME``, ``--springs F.csv``: read by :func:`design_from_args`."""
    from app.design.body import PRESETS

    sp.add_argument("--design", metavar="F", help="design JSON file (default: the paper's)")
    sp.add_argument(
        "--preset",
        metavar="NAME",
        help="refit the design to a body: "
        + ", ".join(f"{k} ({p.label})" for k, p in PRESETS.items()),
    )
    sp.add_argument(
        "--springs",
        metavar="F.csv",
        help="spring catalogue for part1/part4/part5 (default: the shipped, generated "
        "assets/springs.csv; a vendor CSV with the same columns)",
    )
    return sp


def design_from_args(args: argparse.Namespace) -> Design:
    """The design a command works on: ``--design F`` or the paper's, its spring parts looked up
    in ``--springs F.csv`` or the shipped catalogue, refitted to the body of ``--preset NAME``
    when given (app.design.body's rule). Every command that takes a design reads it through here."""
    path = getattr(args, "design", None)
    catalogue = None
    if getattr(args, "springs", None) is not None:
        from app.springs.catalogue import load_spring_catalogue

        catalogue = load_spring_catalogue(args.springs)
    design = Design(catalogue=catalogue) if path is None else Design.load(path, catalogue)
    name = getattr(args, "preset", None)
    if name is not None:
        from app.design.body import fit_to_body, preset

        p = preset(name)
        design = fit_to_body(design, p.body_mass_kg, p.height_m)
    return design


def add_model_folder(sp: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """``--out DIR``, ``--height M``, ``--no-meshes``: the model exports' flags (mjcf, osim)."""
    sp.add_argument("--out", required=True, metavar="DIR", help="output folder")
    sp.add_argument("--height", type=float, help="mannequin height, m (default: as for the URDF)")
    sp.add_argument("--no-meshes", action="store_true", help="no visual meshes (faster)")
    return sp


class CountedValues(argparse.Action):
    """A flag followed by a number of values, each read by ``convert``: a wrong count, or a value
    that does not read, is refused as one line (a CliError) naming the flag, the count expected
    and the count received (argparse's own refusal is its usage, six lines and more).

    ``count``: exactly that many values, else ``at_least``; ``what``: the values' names and unit
    as the message says them (``"dtheta0..dtheta5, deg"``); ``noun``: one value's word. ``shown``
    is the flag's metavar in ``--help`` (:class:`HelpFormatter` prints it)."""

    def __init__(self, option_strings, dest, *, count=None, at_least=1, what="", noun="value",
                 convert=str, shown="", **kwargs):  # fmt: skip
        kwargs.setdefault("metavar", noun.upper())
        super().__init__(option_strings, dest, nargs="*", **kwargs)
        self.count, self.at_least, self.what = count, at_least, what
        self.noun, self.convert, self.shown = noun, convert, shown

    def expected(self) -> str:
        n = self.count if self.count is not None else self.at_least
        many = f"{n} {self.noun}{'' if n == 1 else 's'}"
        return (many if self.count is not None else f"at least {many}") + (
            f" ({self.what})" if self.what else ""
        )

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        flag = option_string or self.dest
        n = len(values)
        if (self.count is not None and n != self.count) or n < self.at_least:
            raise CliError(f"{flag}: expected {self.expected()}, got {n}")
        try:
            read = [self.convert(v) for v in values]
        except ValueError:
            bad = next(v for v in values if not _reads(self.convert, v))
            raise CliError(f"{flag}: expected {self.expected()}, got {bad!r}") from None
        setattr(namespace, self.dest, read)


def _reads(convert, text: str) -> bool:
    try:
        convert(text)
    except ValueError:
        return False
    return True


class HelpFormatter(argparse.HelpFormatter):
    """argparse's, printing a :class:`CountedValues` flag's values as ``shown``
    (``--dtheta D0 D1 D2 D3 D4 D5``)."""

    def _format_args(self, action, default_metavar):
        if isinstance(action, CountedValues) and action.shown:
            return action.shown
        return super()._format_args(action, default_metavar)


class Parser(argparse.ArgumentParser):
    """The command line's parser (and, by argparse's rule, its subparsers'): :class:`HelpFormatter`
    unless told otherwise."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)


def add_dtheta(
    parser, flag: str = "--dtheta", help: str = "joint increments in degrees from the initial pose"
) -> None:
    """``--dtheta D0 .. D5`` (or ``flag``), degrees (``parser``: a subparser or a mutually
    exclusive group)."""
    parser.add_argument(
        flag,
        action=CountedValues,
        count=6,
        what="dtheta0..dtheta5, deg",
        noun="number",
        convert=float,
        shown="D0 D1 D2 D3 D4 D5",
        help=help,
    )


class Checked(argparse.Action):
    """One value read by ``convert``, whose refusal (a CliError naming the flag, the value and
    the valid range) reaches the user as one line; argparse would turn it into its usage."""

    def __init__(self, option_strings, dest, *, convert, **kwargs):
        super().__init__(option_strings, dest, **kwargs)
        self.convert = convert

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        setattr(namespace, self.dest, self.convert(values))


PORT_RANGE = (1, 65535)


def port_number(text: str) -> int:
    """A TCP port, 1-65535 (``--port``); anything else is refused naming the flag and the range."""
    lo, hi = PORT_RANGE
    try:
        port = int(text)
    except ValueError:
        port = None
    if port is None or not lo <= port <= hi:
        raise CliError(f"--port {text} is invalid: expected a port number in {lo}-{hi}")
    return port


def check_port_free(host: str, port: int) -> None:
    """Refuse, as one line, a ``--host``/``--port`` this machine cannot listen on (a port in use,
    an address not its own) before the server starts: the server would walk on to the next free
    port by itself, or die in its thread and leave the process waiting."""
    import errno
    import socket

    try:
        addresses = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except socket.gaierror as exc:
        raise CliError(f"--host {host} is invalid: expected an address of this machine "
                       f"({exc.strerror})") from None  # fmt: skip
    for family, kind, proto, _, address in addresses:
        with socket.socket(family, kind, proto) as s:
            # as the server's own socket: a port left in TIME_WAIT is free, one listened on is not
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                s.bind(address)
            except OSError as exc:
                if exc.errno == errno.EADDRINUSE:
                    raise CliError(
                        f"--port {port} is in use on {host}: stop what listens there, or give "
                        f"another --port ({PORT_RANGE[0]}-{PORT_RANGE[1]})"
                    ) from None
                raise CliError(
                    f"--host {host} is invalid: this machine cannot listen there ({exc.strerror})"
                ) from None


def check_dtheta(design: Design, dtheta_deg: np.ndarray, flag: str = "--dtheta") -> None:
    """Refuse a ``flag`` (``--dtheta``, ``--pose``) outside the design's permitted ranges
    (Table 2), naming the joint."""
    for i, v in enumerate(dtheta_deg):
        lo, hi = design.dtheta_min_deg[i], design.dtheta_max_deg[i]
        if not np.isfinite(v) or not lo <= v <= hi:
            raise CliError(
                f"{flag} D{i} = {v:g} is invalid: expected a finite increment within "
                f"the permitted range [{lo:g}, {hi:g}] deg of R{i}"
            )


def add_tasks(parser: argparse.ArgumentParser) -> None:
    """``--tasks TASK ...`` for the batch studies (study, population)."""
    parser.add_argument(
        "--tasks",
        action=CountedValues,
        at_least=1,
        what="movements, workspace or a trajectory FILE.csv",
        noun="task",
        shown="TASK [TASK ...]",
        default=["movements"],
        help="movements (Mov 1-3, default), workspace, and/or trajectory FILE.csv",
    )


def add_time_unit(parser: argparse.ArgumentParser) -> None:
    """``--time-unit s|ms`` for the time column of a trajectory CSV."""
    parser.add_argument(
        "--time-unit",
        choices=("s", "ms"),
        default=None,
        help="unit of the trajectory's time column (default s, with a warning when the steps "
        "look like milliseconds)",
    )


def read_json_file(flag: str, path: str) -> object:
    """The JSON document in ``path``, given with ``flag``; a malformed one is refused by line."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8-sig"))
    except json.JSONDecodeError as exc:
        raise InputError(flag, path, f"a JSON file ({exc.msg} at line {exc.lineno})") from None


def progress_bar(total: int, desc: str, unit: str):
    """A terminal progress bar that appears only when the work takes over a second (and only
    on a terminal: tqdm is silent when stderr is redirected)."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, delay=1.0, disable=None, file=sys.stderr)


def say_wrote_model(path: Path, meshes: bool = True) -> None:
    """The line a model export (urdf, mjcf, osim) ends with: the model file and, when meshes were
    asked for, how many mesh files its ``meshes`` folder holds."""
    folder = Path(path).parent / "meshes"
    if meshes and folder.is_dir():
        n = sum(1 for f in folder.iterdir() if f.is_file())
        print(f"wrote {path} and {n} mesh files in {folder}")
    else:
        print(f"wrote {path}")


def warn_unfit_motors(design) -> None:
    """One ``warning: ...`` line on stderr per joint no catalogue motor fits (an export writes
    the strongest there, and says so in the file too)."""
    from app.export.motors import motor_warnings

    for line in motor_warnings(design):
        print(f"warning: {line}", file=sys.stderr)
