"""Demo mode: for visitors and clinicians. A switch (or ``?demo=1`` in the page's address) hides
the technical tabs and tables and answers the clinician's three questions in plain words, each
with one figure (the shoulder, the elbow, the cuffs' comfort; app.wearer's numbers), then a
body-size picker and the movements as big buttons, each with one line on what it does to the
arm; the hand gizmo, the load rings and the cuffs stay in the scene, their technical labels go.

The mode is shared by every browser tab, like the rest of the prototype. ``?demo=1`` is read
by the page itself: a tiny script in an HTML element (an image's error handler, since viser
inserts HTML without running ``<script>``) ticks the switch once when the page opens.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import viser

from app.design.design import Design
from app.ui.handles import set_value
from app.ui.panels.body import PRESET_BY_LABEL, apply_preset, preset_label
from app.ui.panels.movements import Player
from app.ui.readouts.demo import (
    WearerFigures,
    demo_figures,
    movement_html,
    movement_line,
    movement_words,
    movements_title,
)
from app.ui.state import AppContext, Guard, Update
from app.wearer import Poses, anatomy, cuffs, moments

SWITCH_LABEL = "Demo mode"

# Ticks the demo switch once per page when the address has ?demo=1 (demo=0 unticks it).
URL_HOOK_HTML = (
    '<img alt="" style="display:none" src="data:image/gif;base64,AA==" onerror="'
    "(function(){var q=new URLSearchParams(location.search).get('demo');"
    "if(q===null||window.__exoDemoUrl)return;window.__exoDemoUrl=1;var n=0;"
    "var t=setInterval(function(){n++;var l=[].slice.call(document.querySelectorAll('label'))"
    ".find(function(e){return e.textContent.trim()==='" + SWITCH_LABEL + "';});"
    "var i=l&&document.getElementById(l.htmlFor);"
    "if(i){clearInterval(t);if(i.checked!==(q==='1'))i.click();}if(n>100)clearInterval(t);"
    '},100);})()">'
)


class DemoPanel:
    """Built at the top of the panel. ``on_toggle(on)`` is the app's part of the switch (hide
    the technical blocks, narrow the panel)."""

    def __init__(self, ctx: AppContext, player: Player, on_toggle: Callable[[bool], None]):
        self.ctx = ctx
        self.player = player
        self._on_toggle = on_toggle
        self._guard = Guard()
        self._movement_cache: tuple[tuple, WearerFigures] | None = None
        self.cuff_set = cuffs.Cuffs()  # the Wearer tab's cuffs (its defaults)
        gui = ctx.gui
        gui.add_html(URL_HOOK_HTML)
        self.h_switch = gui.add_checkbox(
            SWITCH_LABEL,
            initial_value=False,
            hint="Large plain figures for visitors; hides the technical tabs (also ?demo=1)",
        )
        self.h_switch.on_update(self._switch_cb)
        self.h_figures = gui.add_html("", visible=False)
        self.h_preset = gui.add_dropdown(
            "Body size",
            ("Custom", *PRESET_BY_LABEL),
            initial_value=preset_label(ctx.state),
            visible=False,
        )
        self.h_preset.on_update(self._preset_cb)
        self.h_moves = gui.add_html(movements_title(), visible=False)
        self._buttons: dict[str, viser.GuiButtonHandle] = {}
        self._lines: dict[str, viser.GuiHtmlHandle] = {}
        self.h_buttons = gui.add_folder("Movements", expand_by_default=True, visible=False)
        self._add_buttons()
        player.on_movements_changed(self._add_buttons)

    @property
    def on(self) -> bool:
        return bool(self.h_switch.value)

    def _add_buttons(self) -> None:
        with self.h_buttons:
            for name in self.player.movements:
                if name in self._buttons:
                    continue
                b = self.ctx.gui.add_button(movement_words(name), icon=viser.Icon.PLAYER_PLAY)
                b.on_click(self._play(name))
                self._buttons[name] = b
                line = describe(self.ctx.state.design, self.player.movements[name].dtheta_rad)
                self._lines[name] = self.ctx.gui.add_html(movement_html(name, line))

    def _play(self, name: str) -> Callable[[viser.GuiEvent], None]:
        """A button's callback: play movement ``name``."""
        return lambda _e: self.player.play_movement(name)

    def _switch_cb(self, _event: viser.GuiEvent) -> None:
        with self.ctx.lock:
            self.show(self.on)

    def show(self, on: bool) -> None:
        """Demo view on or off (call under the lock)."""
        self._on_toggle(on)
        for h in (self.h_figures, self.h_preset, self.h_moves, self.h_buttons):
            h.visible = on
        if on:
            self._draw(self.ctx.state.evaluation())

    def _preset_cb(self, _event: viser.GuiEvent) -> None:
        if not self._guard:
            apply_preset(self.ctx, self.h_preset.value)

    def update(self, u: Update) -> None:
        if u.sync_all:
            with self._guard:
                set_value(self.h_preset, preset_label(u.new))
        if self.on:
            self._draw(u.evaluation)

    def _draw(self, ev) -> None:
        self.h_figures.content = demo_figures(ev, self.ctx.catalogue, self.figures())

    def figures(self) -> WearerFigures:
        """The wearer's numbers demo mode shows (app.wearer, the Wearer tab's cuffs): over the
        movement being played (cached per design and movement: the mean relief, the highest
        cuff pressure), else at the pose shown."""
        d = self.ctx.state.design
        if self.player.playing:
            name = self.player.name
            key = (d, name, self.player.duration_s, self.player.profile)
            if self._movement_cache is None or self._movement_cache[0] != key:
                figs = wearer_figures(d, self.player.movement.dtheta_rad, self.cuff_set, name)
                self._movement_cache = (key, figs)
            return self._movement_cache[1]
        return wearer_figures(d, np.radians(self.ctx.state.dtheta_deg)[None], self.cuff_set)

    def close(self) -> None:
        pass


def _pct(value: float) -> float | None:
    return None if value != value else float(value)  # NaN: no effort is needed


def wearer_figures(
    design: Design, dtheta_rad: np.ndarray, cuff_set: cuffs.Cuffs, movement: str | None = None
) -> WearerFigures:
    """Demo mode's numbers at poses ``dtheta_rad`` (N, 6) rad: the relief of the mean effort
    at the shoulder and the elbow with the springs alone (the report's and the Wearer tab's
    relief, app.wearer.moments), and the higher cuff's peak pressure with the motors on
    (app.wearer.cuffs, the Wearer tab's reading)."""
    p = Poses(design, dtheta_rad)
    un, so = moments.unassisted(design, p), moments.springs_only(design, p)
    relief = {
        part: _pct(
            float(
                moments.relief_pct(
                    getattr(un, f"{part}_magnitude_nmm").mean(),
                    getattr(so, f"{part}_magnitude_nmm").mean(),
                )
            )
        )
        for part in ("shoulder", "elbow")
    }
    loads = cuffs.cuff_loads(design, p, cuff_set, mode="device")
    kpa = {c: float(loads.pressure_kpa(c).max()) for c in ("upper_arm", "forearm")}
    cuff = max(kpa, key=lambda c: kpa[c])
    return WearerFigures(relief["shoulder"], relief["elbow"], kpa[cuff], cuff, movement)


def describe(design: Design, dtheta_rad: np.ndarray) -> str:
    """One line on what a movement (poses (N, 6) rad) does to the wearer's arm, from its first
    and last poses (app.wearer.anatomy's angles)."""
    a = anatomy.angles(design, dtheta_rad[[0, -1]])
    pair = lambda v: (float(v[0]), float(v[1]))  # noqa: E731
    return movement_line(
        pair(a.humeral_elevation_deg), pair(a.plane_of_elevation_deg), pair(a.elbow_flexion_deg)
    )
