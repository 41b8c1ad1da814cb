"""The Workspace tab (app/ui/panels/workspace.py): the cloud's legend."""

from __future__ import annotations

import html

from app.ui.colours import RAMP_CSS


def workspace_legend(
    name: str, unit: str, meaning: str, n: int, lo: float, hi: float, n_grey: int | None
) -> str:
    """Legend of the workspace cloud: what the colour means, its range (over the wearable
    poses), and ``n_grey`` poses a wearer cannot take (None: all are wearable)."""
    grey = (
        ""
        if n_grey is None
        else f"<span style='color:#969696'>■</span> grey: {n_grey} poses a wearer cannot "
        "take (elbow flexion or arm elevation outside the normal range of motion); the device "
        f"reaches them on a bench. The colour range is over the {n - n_grey} wearable poses."
    )
    return (
        f'<div data-testid="ws-legend" style="font-size:0.8em">'
        f"<b>{html.escape(name)}</b> ({unit}): {html.escape(meaning)}. Each dot is one reachable "
        f"wrist position (end effector Q), {n} dots."
        f'<div style="height:10px;background:{RAMP_CSS};border-radius:3px"></div>'
        f'<div style="display:flex;justify-content:space-between"><span>{lo:.0f} {unit}'
        f"</span><span>{hi:.0f} {unit}</span></div>{grey}</div>"
    )
