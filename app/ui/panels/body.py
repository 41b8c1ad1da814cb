"""Body tab: a body-size preset, body mass and height, and the arm segments."""

from __future__ import annotations

import viser

from app.design.body import BODY_MASS_RANGE_KG, HEIGHT_RANGE_M, PRESETS
from app.ui.handles import set_value
from app.ui.readouts.common import error_html
from app.ui.state import AppContext, Guard, PrototypeState, Update

BODY_SLIDERS = (
    ("m1", "m1 · upper arm mass, kg", 0.5, 6.0, 0.05),
    ("m2", "m2 · forearm mass, kg", 0.3, 4.0, 0.05),
    ("l4", "l4 · upper arm length, mm", 200.0, 420.0, 1.0),
    ("l5", "l5 · forearm length, mm", 150.0, 350.0, 1.0),
    ("a4_frac", "a4/l4 · arm centre of mass", 0.2, 0.8, 0.005),
    ("a5_frac", "a5/l5 · forearm centre of mass", 0.2, 0.8, 0.005),
)
PRESET_BY_LABEL = {p.label: p for p in PRESETS.values()}


def preset_label(s: PrototypeState) -> str:
    """The preset whose body mass and height the state has, or "Custom"."""
    return next(
        (
            p.label
            for p in PRESETS.values()
            if (p.body_mass_kg, p.height_m) == (s.body_mass_kg, s.height_m)
        ),
        "Custom",
    )


def apply_preset(ctx: AppContext, label: str) -> None:
    """Set body mass and height from the preset called ``label`` (ignored if unknown)."""
    p = PRESET_BY_LABEL.get(label)
    if p is not None:
        ctx.apply(lambda s: s.with_body(p.body_mass_kg, p.height_m), sync="all")


class BodyPanel:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        self._guard = Guard()
        gui = ctx.gui
        d = ctx.state.design
        self.h_fields: dict[str, viser.GuiSliderHandle[float]] = {}
        with gui.add_folder("Body size"):
            self.h_preset = gui.add_dropdown(
                "Preset",
                ("Custom", *PRESET_BY_LABEL),
                initial_value=PRESETS["male_p50"].label,
                hint="Body mass and height percentiles: " + PRESETS["male_p95"].source,
            )
            self.h_preset.on_update(self._preset_cb)
            # PrototypeState.__post_init__ sets both from the design when not given
            assert ctx.state.body_mass_kg is not None and ctx.state.height_m is not None
            self.h_mass = gui.add_slider(
                "Body mass, kg",
                min=BODY_MASS_RANGE_KG[0],
                max=BODY_MASS_RANGE_KG[1],
                step=0.5,
                initial_value=ctx.state.body_mass_kg,
            )
            self.h_height = gui.add_slider(
                "Body height, m",
                min=HEIGHT_RANGE_M[0],
                max=HEIGHT_RANGE_M[1],
                step=0.01,
                initial_value=ctx.state.height_m,
            )
            self.h_mass.on_update(self._body_cb)
            self.h_height.on_update(self._body_cb)
            gui.add_markdown(
                "Scales m1, m2 with body mass and l4, l5 with height from the paper's "
                "80 kg, 1.80 m subject (Dempster's fractions)."
            )
        with gui.add_folder("Arm segments"):
            for key, label, lo, hi, step in BODY_SLIDERS:
                h = gui.add_slider(
                    label, min=lo, max=hi, step=step, initial_value=float(getattr(d, key))
                )
                h.on_update(self._field_cb(key, h))
                self.h_fields[key] = h
        self.h_error = gui.add_html(error_html(None, "body-error"))

    def _preset_cb(self, _event: viser.GuiEvent) -> None:
        if not self._guard:
            apply_preset(self.ctx, self.h_preset.value)

    def _body_cb(self, _event: viser.GuiEvent) -> None:
        if self._guard:
            return
        mass, height = float(self.h_mass.value), float(self.h_height.value)
        self.ctx.apply(lambda s: s.with_body(mass, height), sync="all")

    def _field_cb(self, key: str, h: viser.GuiSliderHandle[float]):
        def cb(_event: viser.GuiEvent) -> None:
            if self._guard:
                return
            value = float(h.value)
            self.ctx.apply(lambda s: s.with_design_values("body", **{key: value}))

        return cb

    def update(self, u: Update) -> None:
        s, d = u.new, u.new.design
        if u.sync_all:
            assert s.body_mass_kg is not None and s.height_m is not None  # see __init__
            with self._guard:
                for key, h in self.h_fields.items():
                    set_value(h, float(getattr(d, key)))
                set_value(self.h_mass, s.body_mass_kg)
                set_value(self.h_height, s.height_m)
                set_value(self.h_preset, preset_label(s))
        msg = s.messages.get("body")
        if msg != u.old.messages.get("body") or u.sync_all:
            self.h_error.content = error_html(msg, "body-error")

    def close(self) -> None:
        pass
