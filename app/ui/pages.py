"""The browser pages: each has a view of its own; the design, the pose and the results are shared.

What belongs to a page (viser's ``client.gui`` / ``client.scene`` / ``client.camera``): demo
mode, the open tab (viser keeps it in the browser), the camera and the overlays it shows (its
workspace cloud). What is shared by every page (``server.gui`` / ``server.scene``, one
``PrototypeState`` behind a lock): the design, the pose, the optimiser's and studies' results,
and design A of a comparison. A panel with a per-page part has ``attach(page)``
(``app.ui.state.PerPage``); ``PageView`` holds the parts of one page.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TypeVar

import viser

from app.ui.state import Panel

P = TypeVar("P")


@dataclass
class PageView:
    """One page's own GUI, scene and camera (an ``app.ui.state.Page``) and its panels' parts.
    A stand-in page (tests) uses the shared GUI and scene and has no camera."""

    gui: viser.GuiApi
    scene: viser.SceneApi
    camera: viser.CameraHandle | None
    parts: list[Panel] = field(default_factory=list)
    framed_aspect: float | None = None  # the aspect ratio its camera was last framed for

    def part(self, kind: type[P]) -> P:
        """The one part of type ``kind``."""
        found = [p for p in self.parts if isinstance(p, kind)]
        if len(found) != 1:
            raise LookupError(f"{len(found)} page parts of type {kind.__name__}")
        return found[0]

    def close(self) -> None:
        for p in self.parts:
            p.close()
        self.parts = []
