"""``python -m app screenshot``: the browser app rendered to a PNG by headless Chromium, at a
pose, a tab, a movement time or a part of the design study."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from app.cli.common import CliError, add_design, add_dtheta, check_dtheta, design_from_args
from app.studies.movements import PROFILES

NAME = "screenshot"
HELP = "render the browser app to a PNG"


def register(sub) -> argparse.ArgumentParser:
    sp = add_design(sub.add_parser(NAME, help=HELP))
    sp.add_argument("--out", required=True, metavar="FILE.png", help="PNG to write")
    add_dtheta(sp)
    sp.add_argument(
        "--view", choices=("front", "side", "top"), help="camera (default: the app's own view)"
    )
    sp.add_argument("--workspace", action="store_true", help="show the workspace cloud")
    sp.add_argument(
        "--relief",
        action="store_true",
        help="show the workspace cloud coloured by shoulder relief (opens that tab; waits for "
        "its map)",
    )
    sp.add_argument(
        "--tab", metavar="NAME", help="panel tab to open (default Pose; Movements with --time)"
    )
    sp.add_argument("--time", type=float, metavar="S", help="Mov 3 at this time, s (0..5)")
    sp.add_argument(
        "--duration", type=float, metavar="S", help="Mov 1-3 take this long, s (default 5)"
    )
    sp.add_argument(
        "--profile", choices=PROFILES, help="speed profile of Mov 1-3 (default linear, the paper's)"
    )
    sp.add_argument(
        "--set",
        action="append",
        metavar="FIELD=VALUE",
        help="move a spring/body/tool slider, e.g. d01=150 or payload_kg=1.5 (repeatable; "
        "invalid values show the app's message)",
    )
    sp.add_argument(
        "--scroll-to",
        metavar="TEXT",
        help='scroll the panel to this text, e.g. "R4 torque over time, N·mm"',
    )
    sp.add_argument("--width", type=int, default=1280, help="pixels (default 1280)")
    sp.add_argument("--height", type=int, default=800, help="pixels (default 800)")
    sp.add_argument("--demo", action="store_true", help="demo mode (the page opened as ?demo=1)")
    sp.add_argument(
        "--compare",
        action="store_true",
        help="keep the design as A before --set, which then changes B (A/B comparison)",
    )
    sp.add_argument(
        "--study",
        choices=("map", "pareto", "population"),
        help="run a part of the Design study tab and show it (opens that tab): the grid study "
        "(map, its default keys), the random sample (pareto) or the population check",
    )
    sp.add_argument(
        "--optimise",
        action="store_true",
        help="run the Design tools tab's spring optimiser (after --set) and apply its result "
        "(opens that tab)",
    )
    return sp


def _settings(items: list[str] | None) -> tuple[tuple[str, float], ...]:
    """``--set FIELD=NUMBER`` items as (field, number) pairs."""
    settings = []
    for item in items or ():
        key, sep, value = item.partition("=")
        try:
            number = float(value) if sep else None
        except ValueError:
            number = None
        if number is None:
            raise CliError(f"--set {item!r} is invalid: expected FIELD=NUMBER, e.g. d01=150")
        settings.append((key.strip(), number))
    return tuple(settings)


def _tab(args: argparse.Namespace) -> str:
    """The tab asked for, else the one the other flags show: Design study with --study,
    Design tools with --optimise, Movements with --time/--duration/--profile, else Pose."""
    if args.tab:
        return args.tab
    if args.study:
        return "Design study"
    if args.optimise:
        return "Design tools"
    if args.relief:
        return "Workspace"
    if (args.time, args.duration, args.profile) != (None,) * 3:
        return "Movements"
    return "Pose"


def run(args: argparse.Namespace) -> None:
    from app.ui.screenshot import ScreenshotError, Shot, render  # viser, Chromium: only here

    design = design_from_args(args)
    if args.dtheta is not None:
        check_dtheta(design, np.asarray(args.dtheta, dtype=float))
    shot = Shot(
        dtheta_deg=args.dtheta,
        view=args.view,
        workspace=args.workspace,
        relief=args.relief,
        tab=_tab(args),
        movement_time_s=args.time,
        movement_duration_s=args.duration,
        movement_profile=args.profile,
        scroll_to=args.scroll_to,
        settings=_settings(args.set),
        width=args.width,
        height=args.height,
        demo=args.demo,
        compare=args.compare,
        study=args.study,
        optimise=args.optimise,
    )
    try:
        out = render(Path(args.out), design, shot)
    except ScreenshotError as exc:
        raise CliError(str(exc)) from exc
    print(f"wrote {out}")
