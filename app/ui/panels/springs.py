"""Springs tab: b, c, d0 of each spring, a stiffness override and the zero-free-length switch;
a catalogue part and its cable per spring, and a vendor's spring catalogue upload; the
installation rules of catalogue springs (app.springs.rules: load fraction, margin, clearance,
the threaded adjuster, force limit), one number box per design key. Fitting a part that the current
cable would over-extend sets the shortest cable that keeps it within its maximum extension.

With a part, the spring's k and d0 come from the part and the cable: the d0 slider and the k box
then show the part's equivalent free length and rate, read-only, and a button turns the part back
into the idealised spring it stands for (same k and d0).
"""

from __future__ import annotations

import viser

from app.core.errors import CatalogueError
from app.design.fields import FIELDS, RULE_KEYS
from app.springs.catalogue import SPRINGS_PATH, default_catalogue, parse_spring_catalogue
from app.ui.handles import set_value
from app.ui.number_field import TYPED_STYLE, NumberField
from app.ui.readouts.common import error_html
from app.ui.readouts.springs import catalogue_html, spring_part_html
from app.ui.state import AppContext, Guard, Update

# (field, label, min, max, step) of the spring sliders, in the design's units.
SPRING_SLIDERS = {
    "R1": (
        ("b1", "b1 · along link, mm", 5.0, 200.0, 0.5),
        ("c1", "c1 · anchor height, mm", 5.0, 120.0, 0.5),
        ("d01", "d01 · free length, mm", 0.0, 200.0, 0.5),
    ),
    "R4": (
        ("b4", "b4 · along arm, mm", 5.0, 300.0, 0.5),
        ("c4", "c4 · anchor height, mm", 5.0, 120.0, 0.5),
        ("d04", "d04 · free length, mm", 0.0, 200.0, 0.5),
    ),
    "R5": (
        ("b5", "b5 · along forearm, mm", 5.0, 250.0, 0.5),
        ("c5", "c5 · anchor height, mm", 5.0, 120.0, 0.5),
        ("d05", "d05 · free length, mm", 0.0, 200.0, 0.5),
    ),
}
CABLE_MAX_MM = 300.0


class SpringsPanel:
    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        self._guard = Guard()
        gui = ctx.gui
        # each design field's typed box and slider (b1 ... d05) or typed box (k*, cable*,
        # rules); h_fields: the slider, or the field for a box alone (tests set their values)
        self.fields: dict[str, NumberField] = {}
        self.h_fields: dict[str, viser.GuiSliderHandle[float] | NumberField] = {}
        self.h_part: dict[str, viser.GuiTextHandle] = {}  # part number typed, per spring
        self.h_fit: dict[str, viser.GuiButtonHandle] = {}
        self.h_ideal: dict[str, viser.GuiButtonHandle] = {}
        self.h_part_info: dict[str, viser.GuiHtmlHandle] = {}
        self.h_errors: dict[str, viser.GuiHtmlHandle] = {}  # per spring; h_error: the others
        gui.add_html(TYPED_STYLE)
        self.h_zfl = gui.add_checkbox(
            "Zero-free-length springs (d0 = 0)",
            initial_value=False,
            hint="Ideal springs: balance R1 exactly (Eq. 4)",
        )
        self.h_zfl.on_update(self._zfl_cb)
        for joint, fields in SPRING_SLIDERS.items():
            with gui.add_folder(f"Spring at {joint}"):
                for key, label, lo, hi, step in fields:
                    self._field(key, label, slider=(lo, hi, step))
                n = joint[1]
                self._field("k" + n, f"k{n} override, N/mm (0 = synthesised)", valid=(0.0, 100.0))
                # this spring's errors, next to its controls (not under the whole tab)
                self.h_errors[joint] = gui.add_html(error_html(None, f"springs-error-{joint}"))
                self._part_controls(joint)
        with gui.add_folder("Spring catalogue", expand_by_default=False):
            self.h_catalogue = gui.add_html("")
            up = gui.add_upload_button(
                "Load a vendor's spring catalogue (CSV)",
                icon=viser.Icon.UPLOAD,
                mime_type="text/csv",
            )
            up.on_upload(self._catalogue_cb)
            self.h_upload = up
            self.h_catalogue_msg = gui.add_html(error_html(None, "catalogue-error"))
        with gui.add_folder("Installation rules (catalogue springs)", expand_by_default=False):
            # each rule a design key, range from the field table
            for key in RULE_KEYS:
                unit, words, _ = FIELDS[key]
                self._field(key, f"{key}, {unit}", hint=words)
        self.h_error = gui.add_html(error_html(None, "springs-error"))

    def _part_controls(self, joint: str) -> None:
        """Part number, cable, what the part is and does, and the way back to an idealised
        spring, in ``joint``'s folder."""
        gui, n = self.ctx.gui, joint[1]
        part = self.ctx.state.design.spring_part(joint)[0]
        self.h_part[joint] = gui.add_text(
            f"Part number (spring at {joint})",
            initial_value="" if part is None else part.part,
            hint="A part number of the spring catalogue, e.g. ES-1.80-14.4-12; then press Fit",
        )
        self.h_fit[joint] = gui.add_button(f"Fit this part at {joint}", icon=viser.Icon.CHECK)
        self.h_fit[joint].on_click(self._fit_cb(joint))
        self._field("cable" + n, f"cable{n} · cable in line, mm", valid=(0.0, CABLE_MAX_MM))
        self.h_ideal[joint] = gui.add_button(
            f"Use an idealised spring at {joint} (same k, d0)", icon=viser.Icon.ARROW_BACK_UP
        )
        self.h_ideal[joint].on_click(self._ideal_cb(joint))
        self.h_part_info[joint] = gui.add_html("")

    def _field(
        self,
        key: str,
        label: str,
        slider: tuple[float, float, float] | None = None,
        valid: tuple[float, float] | None = None,
        hint: str | None = None,
    ) -> None:
        """The typed box (and slider) of design field ``key``; a 0 typed into a k box means
        "synthesised" (None)."""
        rng = FIELDS[key][2]
        if valid is None:
            assert rng is not None  # every field without its own range has one in the table
            valid = (float(rng.lo), float(rng.hi))
        section = _section(key)

        def submit(x: float) -> None:
            v = (x or None) if key.startswith("k") else x
            self.ctx.apply(lambda s: s.with_design_values(section, **{key: v}))

        def refuse(note: str) -> None:
            self.ctx.apply(lambda s: s.with_message(section, note))

        f = NumberField(
            self.ctx.gui, label, name=key, unit=FIELDS[key][0], valid=valid,
            initial=self._in_use(key), submit=submit, refuse=refuse,
            current=lambda: self._in_use(key), lock=self.ctx.lock, slider=slider, hint=hint,
        )  # fmt: skip
        self.fields[key] = f
        self.h_fields[key] = f.h_slider if f.h_slider is not None else f

    def _in_use(self, key: str) -> float:
        """The value the model uses for field ``key`` (a part's equivalent d0 and k; 0 for a
        k left to the synthesis)."""
        d = self.ctx.state.design
        joint = "R" + key[-1]
        spring_key = key not in RULE_KEYS and key.startswith(("d0", "k"))
        if spring_key and (key.startswith("d0") or d.spring_part(joint)[0] is not None):
            v = d.spring(joint)[2 if key.startswith("d0") else 3]
        else:
            v = getattr(d, key)
        return 0.0 if v is None else float(v)

    def _zfl_cb(self, _event: viser.GuiEvent) -> None:
        if self._guard:
            return
        on = bool(self.h_zfl.value)
        self.ctx.apply(lambda s: s.with_zfl(on), sync="all")

    def _fit_cb(self, joint: str):
        def cb(_event: viser.GuiEvent) -> None:
            name = self.h_part[joint].value.strip() or None
            n = joint[1]
            values = {"part" + n: name, **self._fitting_cable(joint, name)}
            section = f"springs/{joint}"
            self.ctx.apply(lambda s: s.with_design_values(section, **values), sync="all")

        return cb

    def _fitting_cable(self, joint: str, name: str | None) -> dict[str, float]:
        """{cable*: the shortest setting that keeps part ``name`` within its maximum extension
        with the design's margin} when the current cable would over-extend it (such a design is
        refused), else {} (an unknown part is refused by the design itself)."""
        from app.model.springs import length_range_mm

        d = self.ctx.state.design
        part = (d.catalogue or default_catalogue()).parts.get(name or "")
        if part is None:
            return {}
        cable = getattr(d, "cable" + joint[1])
        need = length_range_mm(d, joint)[1] - part.max_extended_length_mm
        if cable >= need:
            return {}
        margin = d.install_rules().long_margin_mm(part)
        return {"cable" + joint[1]: round(need + margin + 0.05, 1)}

    def _ideal_cb(self, joint: str):
        def cb(_event: viser.GuiEvent) -> None:
            key = "part" + joint[1]
            self.ctx.apply(lambda s: s.with_design_values(_section(key), **{key: None}), sync="all")

        return cb

    def _catalogue_cb(self, event: viser.GuiEvent) -> None:
        f = event.target.value
        self.load_catalogue(f.name, f.content)

    def load_catalogue(self, name: str, content: bytes) -> None:
        """An uploaded spring CSV: checked by the catalogue loader; a malformed file, or one
        without the design's part numbers, is refused with the reason and changes nothing.
        (Public because viser 1.1.1 cannot set an upload button's value from Python.)"""
        try:
            catalogue = parse_spring_catalogue(content.decode("utf-8-sig"), name)
        except UnicodeDecodeError:
            self.catalogue_message(f"{name}: not a UTF-8 text file. Nothing was changed.")
            return
        except CatalogueError as exc:
            self.catalogue_message(f"{exc}. Nothing was changed.")
            return
        self.ctx.apply(lambda s: s.with_spring_catalogue(catalogue))
        msg = self.ctx.state.messages.get("catalogue")
        self.catalogue_message(msg, ok="" if msg else f"Loaded {name}: {len(catalogue)} parts.")

    def catalogue_message(self, error: str | None, ok: str = "") -> None:
        self.h_catalogue_msg.content = error_html(error, "catalogue-error", ok=ok)

    def update(self, u: Update) -> None:
        s, d = u.new, u.new.design
        sections = ("springs", *(f"springs/{j}" for j in SPRING_SLIDERS))
        msgs = {k: s.messages.get(k) for k in sections}
        msg_changed = any(msgs[k] != u.old.messages.get(k) for k in sections)
        if msg_changed and not u.sync_all:  # a refused part number: show the one in use
            with self._guard:
                for joint in SPRING_SLIDERS:
                    part = d.spring_part(joint)[0]
                    set_value(self.h_part[joint], "" if part is None else part.part)
        for key, f in self.fields.items():  # every box and slider: the value in use
            f.show(self._in_use(key))
        if u.sync_all:
            with self._guard:
                for joint in SPRING_SLIDERS:
                    n = joint[1]
                    part = d.spring_part(joint)[0]
                    set_value(self.h_part[joint], "" if part is None else part.part)
                    has = part is not None
                    self.fields["d0" + n].disabled = s.zfl or has  # the part gives d0, k
                    self.fields["k" + n].disabled = has
                    self.fields["cable" + n].disabled = not has
                    self.h_ideal[joint].visible = has
                set_value(self.h_zfl, s.zfl)
        if u.sync_all or u.design_changed or u.new.design.catalogue is not u.old.design.catalogue:
            for joint in SPRING_SLIDERS:
                self.h_part_info[joint].content = spring_part_html(d, joint)
            cat = d.catalogue or default_catalogue()
            self.h_catalogue.content = catalogue_html(
                SPRINGS_PATH.name if d.catalogue is None else cat.source,
                len(cat),
                d.catalogue is None,
            )
        if msg_changed or u.sync_all:
            self.h_error.content = error_html(msgs["springs"], "springs-error")
            for joint, h_msg in self.h_errors.items():
                h_msg.content = error_html(msgs[f"springs/{joint}"], f"springs-error-{joint}")

    def close(self) -> None:
        for f in self.fields.values():
            f.close()


def _section(key: str) -> str:
    """Where the error of a change of design field ``key`` shows: its spring's folder
    ('springs/R4' for b4, c4, d04, k4, cable4, part4), else under the tab ('springs')."""
    joint = "R" + key[-1]
    return f"springs/{joint}" if joint in SPRING_SLIDERS and key not in RULE_KEYS else "springs"
