"""The hand gizmo (app/ui/panels/hand.py): how to drag it, or by how much a drag missed."""

from __future__ import annotations

import html

from app.ui.readouts.common import STYLE


def reach_html(miss_mm: float | None, reason: str = "") -> str:
    """Under the summary: how to drag the hand, or by how much the last drag missed and why
    (``reason``: app.studies.ik's, e.g. out of the device's reach, or reachable only outside
    the wearer's range of motion)."""
    if miss_mm is None:
        return (
            '<div data-testid="reach" data-miss-mm="0" class="exo-note" style="font-size:0.78em">'
            "Drag the arrows at the hand to move the arm; the joints follow.</div>"
        )
    words = (  # the reason says by how much (app.studies.ik), else say it here
        html.escape(reason, quote=False)
        if reason
        else f"it stops {miss_mm:.0f} mm short, at the closest point the joint limits and "
        "the wearer's range of motion allow"
    )
    return (
        f'{STYLE}<div data-testid="reach" data-miss-mm="{miss_mm:.0f}" class="exo-err">'
        f"The hand cannot reach there: {words}.</div>"
    )
