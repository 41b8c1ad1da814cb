"""The steps of a screenshot (app/ui/screenshot.py) that drive the app's own controls: run a
part of the Design study tab or the spring optimiser, set the movements' timing."""

from __future__ import annotations

import re

from app.ui.screenshot import ScreenshotError, Shot

STUDY_PARTS = ("map", "pareto", "population")


def run_study_part(app, part: str, timeout_s: float = 120.0) -> None:
    """Run the Design study tab's grid study ("map", its default keys), its random sample
    ("pareto") or its population check ("population") and wait for it; a refusal or an error
    is a ScreenshotError."""
    if part not in STUDY_PARTS:
        raise ScreenshotError(
            f"--study {part!r} is unknown: expected one of {', '.join(STUDY_PARTS)}"
        )
    p = app.study
    start, msg = {
        "map": (p.start, p.h_run_msg),
        "pareto": (p.start_sample, p.h_sample_msg),
        "population": (p.start_population, p.h_pop_msg),
    }[part]
    start()
    p.wait(timeout_s)
    if "exo-err" in msg.content:
        text = re.sub(r"<[^>]+>", "", msg.content.split("</style>")[-1]).strip()
        raise ScreenshotError(f"--study {part}: {text}")


def run_optimiser(app, timeout_s: float = 300.0) -> None:
    """Press the Design tools tab's "Optimise springs", wait for it and apply its result (as
    "Apply optimised springs" does); a refusal or an error is a ScreenshotError."""
    t = app.tools
    t.start()
    t.wait(timeout_s)
    if t.result is None:
        text = re.sub(r"<[^>]+>", "", t.h_result.content).strip()
        raise ScreenshotError(f"--optimise: {text or 'the optimiser gave no result'}")
    t.apply()


def timing_labels(shot: Shot) -> tuple[float | None, str | None]:
    """The Movements tab's Duration value and Speed profile label for ``shot``, checked."""
    from app.studies.movements import PROFILES
    from app.ui.panels.movements import DURATION_RANGE_S, PROFILE_LABELS

    d, label = shot.movement_duration_s, None
    if d is not None:
        lo, hi = DURATION_RANGE_S
        if not lo <= d <= hi:
            raise ScreenshotError(f"--duration {d:g} s is outside the app's {lo:g}..{hi:g} s")
    if shot.movement_profile is not None:
        if shot.movement_profile not in PROFILES:
            raise ScreenshotError(
                f"--profile {shot.movement_profile!r} is unknown: expected {', '.join(PROFILES)}"
            )
        label = next(k for k, v in PROFILE_LABELS.items() if v == shot.movement_profile)
    return d, label


def set_timing(app, shot: Shot) -> None:
    """Mov 1-3's duration and speed profile, through the Movements tab's own controls."""
    duration, label = timing_labels(shot)
    if duration is not None:
        app.player.h_duration.value = float(duration)
    if label is not None:
        app.player.h_profile.value = label
