"""Body tab: a body-size preset, body mass and height, and the arm segments."""

from __future__ import annotations

from collections.abc import Callable

import viser

from app.design.body import BODY_MASS_RANGE_KG, HEIGHT_RANGE_M, PRESETS
from app.design.fields import FIELDS
from app.ui.handles import set_value
from app.ui.number_field import TYPED_STYLE, NumberField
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
        self.h_fields: dict[str, viser.GuiSliderHandle[float]] = {}
        self.fields: dict[str, NumberField] = {}  # typed box and slider of each number
        gui.add_html(TYPED_STYLE)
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
            self.h_mass = self._field(
                "body_mass_kg", "Body mass, kg", "kg", BODY_MASS_RANGE_KG, 0.5, self._body(0)
            )
            self.h_height = self._field(
                "height_m", "Body height, m", "m", HEIGHT_RANGE_M, 0.01, self._body(1)
            )
            gui.add_markdown(
                "Scales m1, m2 with body mass and l4, l5 with height from the paper's "
                "80 kg, 1.80 m subject (Dempster's fractions)."
            )
        with gui.add_folder("Arm segments"):
            for key, label, lo, hi, step in BODY_SLIDERS:
                self.h_fields[key] = self._field(
                    key, label, FIELDS[key][0], (lo, hi), step, self._design_value(key)
                )
        self.h_error = gui.add_html(error_html(None, "body-error"))

    def _preset_cb(self, _event: viser.GuiEvent) -> None:
        if not self._guard:
            apply_preset(self.ctx, self.h_preset.value)

    def _field(
        self,
        key: str,
        label: str,
        unit: str,
        span: tuple[float, float],
        step: float,
        submit: Callable[[float], None],
    ) -> viser.GuiSliderHandle[float]:
        """The typed box and slider of ``key`` (a design field, or the body's mass or
        height); the slider."""
        rng = FIELDS[key][2] if key in FIELDS else None
        valid = span if rng is None else (float(rng.lo), float(rng.hi))
        f = NumberField(
            self.ctx.gui, label, name=key, unit=unit, valid=valid,
            initial=self._in_use(key), submit=submit, refuse=self._refuse,
            current=lambda: self._in_use(key), lock=self.ctx.lock, slider=(*span, step),
        )  # fmt: skip
        self.fields[key] = f
        assert f.h_slider is not None
        return f.h_slider

    def _in_use(self, key: str) -> float:
        s = self.ctx.state
        if key in ("body_mass_kg", "height_m"):
            v = getattr(s, key)
            assert v is not None  # PrototypeState.__post_init__ sets both
            return float(v)
        return float(getattr(s.design, key))

    def _body(self, which: int) -> Callable[[float], None]:
        """Body mass (0) or height (1) set, the other kept: the design is refitted."""

        def submit(x: float) -> None:
            def change(s: PrototypeState) -> PrototypeState:
                assert s.body_mass_kg is not None and s.height_m is not None
                mass, height = (x, s.height_m) if which == 0 else (s.body_mass_kg, x)
                return s.with_body(mass, height)

            self.ctx.apply(change, sync="all")

        return submit

    def _design_value(self, key: str) -> Callable[[float], None]:
        def submit(x: float) -> None:
            self.ctx.apply(lambda s: s.with_design_values("body", **{key: x}))

        return submit

    def _refuse(self, note: str) -> None:
        self.ctx.apply(lambda s: s.with_message("body", note))

    def update(self, u: Update) -> None:
        s = u.new
        for key, f in self.fields.items():  # every box and slider: the value in use
            f.show(self._in_use(key))
        if u.sync_all:
            with self._guard:
                set_value(self.h_preset, preset_label(s))
        msg = s.messages.get("body")
        if msg != u.old.messages.get("body") or u.sync_all:
            self.h_error.content = error_html(msg, "body-error")

    def close(self) -> None:
        for f in self.fields.values():
            f.close()
