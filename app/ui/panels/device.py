"""Body tab, second block: a tool held in the hand (payload, kg; drawn as a box at the wrist
point Q) and the device's own weight (the paper's massless device, or the links and motors of
``examples/realistic.json``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import viser

from app.core.paths import example
from app.design.design import Design
from app.design.fields import FIELDS
from app.ui.handles import set_value
from app.ui.number_field import TYPED_STYLE, NumberField
from app.ui.readouts.common import error_html
from app.ui.state import AppContext, Guard, PrototypeState, Update

REALISTIC_PATH = example("realistic.json")
PAYLOAD_SLIDER = ("payload_kg", "Tool in the hand, kg", 0.0, 10.0, 0.1)
PAPER_DEVICE = "Paper: massless device"
REALISTIC_DEVICE = "Realistic device (links and motors)"
CUSTOM_DEVICE = "Custom (from the design file)"
TOOL_DENSITY_KG_M3 = 2700.0  # the box drawn is an aluminium cube of the payload's mass
TOOL_RGB = (73, 80, 87)


def realistic_values(path: Path = REALISTIC_PATH) -> dict[str, object]:
    """The device keys of the realistic example (its payload is left to the slider)."""
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    return {k: v for k, v in data.items() if k != "payload_kg"}


def device_label(design: Design, realistic: dict[str, object]) -> str:
    """Which device weight ``design`` carries: the paper's, the realistic one, or another."""
    paper = Design.paper()
    if all(getattr(design, k) == getattr(paper, k) for k in realistic):
        return PAPER_DEVICE
    if all(getattr(design, k) == v for k, v in realistic.items()):
        return REALISTIC_DEVICE
    return CUSTOM_DEVICE


def tool_side_m(payload_kg: float) -> float:
    """Edge of the cube drawn for a payload, m (0 for none)."""
    return float(np.cbrt(max(payload_kg, 0.0) / TOOL_DENSITY_KG_M3))


class DevicePanel:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        self._guard = Guard()
        gui = ctx.gui
        d = ctx.state.design
        self.realistic = realistic_values()
        self.h_fields: dict[str, viser.GuiSliderHandle[float]] = {}
        with gui.add_folder("Tool in the hand and device weight"):
            gui.add_html(TYPED_STYLE)
            key, label, lo, hi, step = PAYLOAD_SLIDER
            rng = FIELDS[key][2]
            assert rng is not None
            self.payload = NumberField(
                gui, label, name=key, unit="kg", valid=(float(rng.lo), float(rng.hi)),
                initial=float(d.payload_kg), submit=self._payload, refuse=self._refuse,
                current=lambda: float(self.ctx.state.design.payload_kg), lock=ctx.lock,
                slider=(lo, hi, step),
                hint="A tool or part held in the hand: a point mass at the wrist point Q",
            )  # fmt: skip
            assert self.payload.h_slider is not None
            self.h_fields[key] = self.payload.h_slider
            self.h_device = gui.add_dropdown(
                "Device weight",
                (PAPER_DEVICE, REALISTIC_DEVICE),
                initial_value=PAPER_DEVICE,
                hint="Paper: only the arm's weight is carried. Realistic: aluminium links and "
                "the catalogue's motors (examples/realistic.json) hang on the joints too.",
            )
            self.h_device.on_update(self._device_cb)
            self.h_note = gui.add_html("")
        self.h_error = gui.add_html(error_html(None, "device-error"))
        side = max(tool_side_m(d.payload_kg), 0.01)
        self.h_tool = ctx.scene.server.scene.add_box(
            "/tool",
            color=TOOL_RGB,
            dimensions=(side, side, side),
            visible=d.payload_kg > 0,
            cast_shadow=False,
            receive_shadow=False,
        )
        self._sent: dict[str, object] = {}

    # ---- callbacks --------------------------------------------------------------------------
    def _payload(self, value: float) -> None:
        self.ctx.apply(lambda s: s.with_design_values("device", payload_kg=value))

    def _refuse(self, note: str) -> None:
        self.ctx.apply(lambda s: s.with_message("device", note))

    def _device_cb(self, _event: viser.GuiEvent) -> None:
        if not self._guard:
            self.set_device(self.h_device.value)

    def set_device(self, label: str) -> None:
        """Put the realistic device's keys on the design, or the paper's (massless) values
        back; every other key (springs, body, payload) is kept."""
        if label == REALISTIC_DEVICE:
            changes = dict(self.realistic)
        elif label == PAPER_DEVICE:
            paper = Design.paper()
            changes = {k: getattr(paper, k) for k in self.realistic}
        else:
            return
        self.ctx.apply(lambda s: s.with_design_values("device", **changes), sync="all")

    # ---- panel ------------------------------------------------------------------------------
    def update(self, u: Update) -> None:
        s, d = u.new, u.new.design
        label = device_label(d, self.realistic)
        self.payload.show(float(d.payload_kg))
        if u.sync_all:
            with self._guard:
                options: tuple[str, ...] = (PAPER_DEVICE, REALISTIC_DEVICE)
                if label == CUSTOM_DEVICE:
                    options = (*options, CUSTOM_DEVICE)
                if tuple(self.h_device.options) != options:
                    self.h_device.options = options
                set_value(self.h_device, label)
        if u.design_changed or u.sync == "all":
            self.h_note.content = _device_note(d, label)
        msg = s.messages.get("device")
        if msg != u.old.messages.get("device") or u.sync_all:
            self.h_error.content = error_html(msg, "device-error")
        self._draw_tool(s, u)

    def _draw_tool(self, s: PrototypeState, u: Update) -> None:
        side = tool_side_m(s.design.payload_kg)
        props: dict[str, object] = {"visible": side > 0}  # h_tool's properties to send
        if side > 0:
            props["dimensions"] = (side, side, side)
            q = self.ctx.scene.to_world(u.evaluation.Q[0])
            props["position"] = tuple(float(x) for x in q)
        for k, v in props.items():
            if self._sent.get(k) != v:
                setattr(self.h_tool, k, v)
                self._sent[k] = v

    def close(self) -> None:
        self.payload.close()


def _device_note(d: Design, label: str) -> str:
    from app.design.bodies import device_bodies

    device_kg = sum(b.mass_kg for b in device_bodies(d) if b.name != "payload")
    tool = f"a {d.payload_kg:g} kg tool in the hand" if d.payload_kg > 0 else "no tool in the hand"
    return (
        f'<p class="exo-note" data-testid="device-note" style="font-size:0.78em">'
        f"Device links and motors: <b>{device_kg:.2f} kg</b>"
        f"{' (the paper leaves them out)' if label == PAPER_DEVICE else ''}; {tool}. Both add "
        "to the holding torques.</p>"
    )
