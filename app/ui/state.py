"""What the browser prototype shows, as plain data: no viser here, so it is testable headless.

One ``PrototypeState`` is shared by every browser tab (one prototype that everyone sees, the
usual viser way, which suits demos); the server guards it with a lock so that two people
dragging at once leave a consistent state: each change is applied whole, in arrival order,
and the latest value wins.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Literal, Protocol, runtime_checkable

import numpy as np
import viser

from app.core.errors import ExoProtoError
from app.design.actuators import Catalogue
from app.design.body import body_height_m, body_mass_kg, fit_to_body
from app.design.design import SPRING_JOINTS, Design, DesignError
from app.design.fields import FIELDS
from app.model.evaluate import Evaluation, evaluate
from app.springs.catalogue import SpringCatalogue
from app.ui.scene import Scene
from app.wearer import anatomy, shoulder


@dataclass(frozen=True)
class PrototypeState:
    """design: the last VALID design; dtheta_deg: (6,) joint increments, degrees."""

    design: Design
    dtheta_deg: tuple[float, ...] = (0.0,) * 6
    body_mass_kg: float | None = None  # None: the body the design's arms stand for
    height_m: float | None = None
    zfl: bool = False
    saved_d0: tuple[float, float, float] | None = None  # free lengths to restore after ZFL
    body_base: Design | None = None  # the design before the first of a run of body changes
    revision: int = 0
    messages: dict[str, str] = field(default_factory=dict)  # section -> error shown there
    design_a: Design | None = None  # the design kept as "A" for an A/B comparison
    height_a_m: float | None = None  # the mannequin height A was kept with
    # the joint speed and acceleration of a movement sample being shown (deg/s, deg/s^2, each
    # (6,)), or None: the pose is held still (the paper's static model)
    motion_deg: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    # "follow the shoulder": R0 and R1 set from the wearer's scapulohumeral rhythm after each
    # slider change of R2..R5 (app.wearer.shoulder.follow); follow_ran_out: where they could not
    follow_shoulder: bool = False
    follow_ran_out: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.height_m is None:
            object.__setattr__(self, "height_m", body_height_m(self.design))
        if self.body_mass_kg is None:
            object.__setattr__(self, "body_mass_kg", body_mass_kg(self.design))

    def evaluation(self) -> Evaluation:
        return evaluate(self.design, np.radians(self.dtheta_deg), *self._motion_rad())

    def _motion_rad(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        if self.motion_deg is None:
            return None, None
        v, a = self.motion_deg
        return np.radians(v), np.radians(a)

    # ---- transitions: each returns a new state; an invalid request keeps the design --------
    def with_joint(self, i: int, value_deg: float) -> PrototypeState:
        """Joint ``i`` set to ``value_deg`` (an increment, deg), kept within Table 2 and within
        the wearer's range of motion (app.wearer.anatomy, the AAOS table) given the other
        joints: a value past either is set to the limit, and the "joints" message says so in
        words. Poses from the API and from movements (``with_pose``) are not limited."""
        lo, hi = self.design.dtheta_min_deg[i], self.design.dtheta_max_deg[i]
        if not math.isfinite(value_deg):
            return self._error("joints", f"R{i}: {value_deg} is not a finite angle")
        v = min(max(float(value_deg), lo), hi)
        note = None
        if v != value_deg:  # shown clamped, and said so
            side = "lowest" if v == lo else "highest"
            note = (
                f"R{i}: {value_deg:g}° is outside Table 2's range [{lo:g}, {hi:g}]°: "
                f"set to {v:g}°, its {side}"
            )
        dtheta = list(self.dtheta_deg)
        dtheta[i] = v
        v_rom, rom_note = _rom_limit(self.design, dtheta, i)
        if rom_note is not None:
            dtheta[i] = v_rom
            note = rom_note if note is None else f"{note}; {rom_note}"
        new = self._ok("joints", dtheta_deg=tuple(dtheta), motion_deg=None)
        if self.follow_shoulder and i in (0, 1):  # the user takes the girdle back
            off = f"R{i} set by hand: following the shoulder is off"
            note = off if note is None else f"{note}; {off}"
            new = replace(new, follow_shoulder=False, follow_ran_out=())
        elif self.follow_shoulder:
            new = new._followed()
        if note is not None:
            new = replace(new, messages={**new.messages, "joints": note})
        return new

    def with_follow(self, on: bool) -> PrototypeState:
        """ "Follow the shoulder" on (R0, R1 set from the rhythm now and after each change of
        R2..R5 by a slider; the arm keeps its direction) or off (the pose is kept)."""
        new = replace(self, follow_shoulder=bool(on), follow_ran_out=(), revision=self.revision + 1)
        return new._followed() if on else new

    def _followed(self) -> PrototypeState:
        f = shoulder.follow(self.design, np.radians(self.dtheta_deg))
        dtheta = tuple(round(float(v), 9) for v in np.degrees(f.dtheta_rad[0]))
        return replace(self, dtheta_deg=dtheta, motion_deg=None, follow_ran_out=tuple(f.ran_out()))

    def with_pose(
        self,
        dtheta_deg: np.ndarray | tuple[float, ...],
        velocity_deg_s: np.ndarray | tuple[float, ...] | None = None,
        acceleration_deg_s2: np.ndarray | tuple[float, ...] | None = None,
    ) -> PrototypeState:
        """A pose, still (no velocity and acceleration given) or in motion (a movement's
        sample: both given, deg/s and deg/s^2; the readouts then gain the inertial part)."""
        clipped = np.clip(
            np.asarray(dtheta_deg, dtype=float),
            self.design.dtheta_min_deg,
            self.design.dtheta_max_deg,
        )
        motion = None
        if velocity_deg_s is not None and acceleration_deg_s2 is not None:
            motion = (
                tuple(float(v) for v in np.asarray(velocity_deg_s, dtype=float)),
                tuple(float(a) for a in np.asarray(acceleration_deg_s2, dtype=float)),
            )
        return self._ok("joints", dtheta_deg=tuple(float(v) for v in clipped), motion_deg=motion)

    def with_design_values(self, section: str, **changes: object) -> PrototypeState:
        """Change design fields (numbers, part numbers, None; what a design file holds, checked
        by ``Design.replace``); on a DesignError keep the last valid design and say why."""
        try:
            design = self.design.replace(**changes)
        except DesignError as exc:
            return self._error(section, _explain(exc, self.design, changes))
        new = self._ok(section, design=design, dtheta_deg=_clip(self.dtheta_deg, design))
        return replace(new, body_base=None)

    def with_message(self, section: str, text: str) -> PrototypeState:
        """The same design and pose, with ``text`` shown in ``section`` (e.g. a number box's
        text that is not a number)."""
        return self._error(section, text)

    def with_design(self, design: Design) -> PrototypeState:
        """A whole new design (an upload): resets the pose and the ZFL switch."""
        return replace(
            self,
            design=design,
            dtheta_deg=(0.0,) * 6,
            motion_deg=None,
            zfl=False,
            saved_d0=None,
            body_base=None,
            body_mass_kg=body_mass_kg(design),
            height_m=body_height_m(design),
            revision=self.revision + 1,
            messages={},
        )

    def with_zfl(self, on: bool) -> PrototypeState:
        """Zero-free-length springs (d0 = 0) on, or the previous free lengths back."""
        if on == self.zfl:
            return self
        d = self.design
        if on:
            # a catalogue part becomes the idealised spring it stands for, then d0 = 0
            saved = tuple(d.spring(j)[2] for j in SPRING_JOINTS)
            parts = {f"part{j[1]}": None for j in SPRING_JOINTS if d.spring_part(j)[0] is not None}
            new = self.with_design_values("springs", d01=0.0, d04=0.0, d05=0.0, **parts)
            return replace(new, zfl=True, saved_d0=saved)  # type: ignore[arg-type]
        paper = Design.paper()
        d01, d04, d05 = self.saved_d0 or (paper.d01, paper.d04, paper.d05)
        new = self.with_design_values("springs", d01=d01, d04=d04, d05=d05)
        return replace(new, zfl=False, saved_d0=None)

    def with_spring_catalogue(self, catalogue: SpringCatalogue) -> PrototypeState:
        """Look the design's part numbers up in ``catalogue`` (a vendor's CSV) from now on; a
        design whose parts are not in it is kept as it is, with the reason."""
        try:
            design = Design.from_dict(self.design.to_dict(), catalogue=catalogue)
        except DesignError as exc:
            return self._error(
                "catalogue",
                f"{catalogue.source} was not loaded: the design's {exc}. Nothing was changed.",
            )
        return self._ok("catalogue", design=design)

    def with_body(self, body_mass_kg: float, height_m: float) -> PrototypeState:
        """Refit the design to a wearer: masses, arm, device links and spring mountings (the
        rule of app.design.body)."""
        base = self.design if self.body_base is None else self.body_base
        try:
            design = fit_to_body(base, body_mass_kg, height_m)
        except ExoProtoError as exc:
            return self._error("body", str(exc))
        new = self._ok("body", design=design, dtheta_deg=_clip(self.dtheta_deg, design))
        new = replace(new, body_base=base)
        return replace(new, body_mass_kg=float(body_mass_kg), height_m=float(height_m))

    def with_a(self, keep: bool) -> PrototypeState:
        """Keep the current design as A (the live one is then B), or forget A."""
        if not keep:
            return replace(self, design_a=None, revision=self.revision + 1)
        return replace(
            self, design_a=self.design, height_a_m=self.height_m, revision=self.revision + 1
        )

    def evaluation_a(self) -> Evaluation | None:
        """A at the current pose, or None without an A."""
        if self.design_a is None:
            return None
        return evaluate(self.design_a, np.radians(self.dtheta_deg), *self._motion_rad())

    def reset_pose(self) -> PrototypeState:
        return self._ok("joints", dtheta_deg=(0.0,) * 6, motion_deg=None)

    def _ok(self, section: str, **changes) -> PrototypeState:
        """A change that took: the errors of its panel go (a section 'panel/place' names the
        place in the panel where its error shows, e.g. 'springs/R4')."""
        panel = section.split("/")[0]
        messages = {k: v for k, v in self.messages.items() if k.split("/")[0] != panel}
        return replace(self, revision=self.revision + 1, messages=messages, **changes)

    def _error(self, section: str, text: str) -> PrototypeState:
        return replace(self, revision=self.revision + 1, messages={**self.messages, section: text})


def _rom_limit(design: Design, dtheta_deg: list[float], i: int) -> tuple[float, str | None]:
    """Joint ``i``'s value kept within the wearer's range of motion, the others held: (value,
    None) when the pose is wearable; else (the nearest wearable value, the note in words), or
    the value itself with a note when no value of this joint is wearable."""
    x = np.radians(np.asarray(dtheta_deg, dtype=float))
    if anatomy.within_rom(design, x)[0]:
        return dtheta_deg[i], None
    v = dtheta_deg[i]
    why = _rom_words(design, x)
    intervals = anatomy.joint_rom_intervals(design, x, i)
    if not intervals:
        return v, f"R{i}: {v:g}° {why}, and no angle of R{i} alone brings it back"
    ends = [float(np.degrees(e)) for pair in intervals for e in pair]
    limit = round(min(ends, key=lambda e: abs(e - v)), 9)  # -16 rather than -15.999999999999996
    return limit, f"R{i}: {v:g}° would {why}: stopped at {limit:.1f}°, the limit"


def _rom_words(design: Design, x: np.ndarray) -> str:
    """What a pose outside the range of motion does to the wearer, in plain words."""
    table = anatomy.rom_table(None)
    a = anatomy.angles(design, x)
    flex = float(a.elbow_flexion_deg[0])
    lo, hi = table.elbow_flexion_deg
    if flex > hi:
        return f"bend the elbow to {flex:.0f}° (normal {lo:g}-{hi:g}°)"
    if flex < lo:
        return f"straighten the elbow past straight, to {flex:.0f}° (normal {lo:g}-{hi:g}°)"
    limit = float(table.elevation_limit_deg(a.plane_of_elevation_deg)[0])
    return (
        f"raise the upper arm to {float(a.humeral_elevation_deg[0]):.0f}° "
        f"(normal up to {limit:.0f}° in this direction)"
    )


def _clip(dtheta_deg: tuple[float, ...], design: Design) -> tuple[float, ...]:
    lo, hi = design.dtheta_min_deg, design.dtheta_max_deg
    return tuple(min(max(v, lo[i]), hi[i]) for i, v in enumerate(dtheta_deg))


def _explain(exc: DesignError, kept: Design, changes: dict[str, object]) -> str:
    """Why a change was refused, naming the field that was changed and the range it must lie
    in with the other values as they are (when one number was changed and another field's
    rule refused it: b4 too short for the free length d04), and the value kept."""
    (key, value), *more = changes.items() if changes else ((exc.key, exc.value),)
    kept_value = getattr(kept, key, None) if not key.startswith("<") else None
    tail = (
        f" Keeping the last valid value, {key} = {kept_value:g}."
        if isinstance(kept_value, float) and not more
        else " Keeping the last valid design."
    )
    shown = f"{value:g}" if isinstance(value, float) else repr(value)
    if more or key == exc.key or not isinstance(value, float) or kept_value is None:
        bad = f"{exc.value:g}" if isinstance(exc.value, float) else repr(exc.value)
        return f"{exc.key} = {bad} cannot be used: expected {exc.expected}.{tail}"
    span = _valid_span(kept, key)
    where = (
        f"{key} must lie in {_round_in(span[0], up=True):g} to {_round_in(span[1], up=False):g}"
        f" {FIELDS[key][0]} with the other values as they are"
        if span is not None
        else f"no {key} fits the other values"
    )
    rule = f"it breaks {exc.key}'s rule, {exc.expected}"
    return f"{key} = {shown} cannot be used: {where}; {rule}.{tail}"


def _valid_span(design: Design, key: str) -> tuple[float, float] | None:
    """The values of ``key`` around the design's own that the design accepts, the other
    fields held (found by bisection within the key's range), or None without a range."""
    rng = FIELDS.get(key, (None, None, None))[2]
    v0 = getattr(design, key)
    if rng is None or not isinstance(v0, float):
        return None

    def ok(v: float) -> bool:
        try:
            design.replace(**{key: v})
        except DesignError:
            return False
        return True

    ends = []
    for end in (rng.lo, rng.hi):
        good, bad = v0, float(end)
        if ok(bad):
            ends.append(bad)
            continue
        for _ in range(40):
            mid = 0.5 * (good + bad)
            good, bad = (mid, bad) if ok(mid) else (good, mid)
        ends.append(good)
    return ends[0], ends[1]


def _round_in(x: float, up: bool, digits: int = 4) -> float:
    """``x`` to ``digits`` significant digits, rounded towards the inside of a range (up for
    its low end), so that the figure shown is itself accepted."""
    if x == 0 or not math.isfinite(x):
        return x
    scale = 10 ** (digits - 1 - math.floor(math.log10(abs(x))))
    return (math.ceil(x * scale) if up else math.floor(x * scale)) / scale


# ---- the interface every panel depends on ---------------------------------------------------
Change = Callable[[PrototypeState], PrototypeState]
# What to copy back into the controls after a change: None (the control that made the change
# already shows it), "joints" (a pose set from elsewhere: IK, playback) or "all".
Sync = Literal["joints", "all"] | None


@dataclass(frozen=True)
class Update:
    """One applied change, as every panel sees it: the states before and after, the new
    state's evaluation (computed once) and what to copy back into the controls."""

    old: PrototypeState
    new: PrototypeState
    evaluation: Evaluation
    sync: Sync = None

    @property
    def design_changed(self) -> bool:
        return self.new.design != self.old.design

    @property
    def a_changed(self) -> bool:
        """True when A was kept, replaced or forgotten."""
        return (self.new.design_a, self.new.height_a_m) != (self.old.design_a, self.old.height_a_m)

    @property
    def sync_joints(self) -> bool:
        """True when joint controls must be set from the state."""
        return self.sync is not None or self.design_changed

    @property
    def sync_all(self) -> bool:
        """True when every design control must be set from the state."""
        return self.sync == "all" or self.design_changed

    @property
    def changed_joints(self) -> tuple[int, ...]:
        """Indices of the joints whose increment changed (all six after a design change)."""
        if self.design_changed:
            return tuple(range(6))
        pairs = zip(self.old.dtheta_deg, self.new.dtheta_deg, strict=True)
        return tuple(i for i, (a, b) in enumerate(pairs) if a != b)


class AppContext(Protocol):
    """What a panel may use of the app: nothing else (no server import, no private calls).

    ``apply`` runs a change under the lock, then hands an ``Update`` to every panel.
    """

    lock: threading.RLock
    catalogue: Catalogue
    gui: viser.GuiApi  # the shared panel; build controls in the current container
    scene: Scene  # the 3D scene: robot, springs, workspace, overlays

    @property
    def state(self) -> PrototypeState: ...

    def apply(self, change: Change, sync: Sync = None) -> None: ...

    def paper_evaluations(self) -> dict[str, Evaluation]: ...


class Panel(Protocol):
    """A tab (or a block of the panel). Built with an ``AppContext`` inside the GUI container
    it belongs to; ``update`` runs under the app's lock after each change."""

    def update(self, u: Update) -> None: ...

    def close(self) -> None: ...


class Page(Protocol):
    """One browser page's own view (what belongs to it, not to the shared design): ``gui`` and
    ``scene`` reach that page alone (viser's ``client.gui`` / ``client.scene``; a client
    element may sit inside a shared folder), ``camera`` is its camera (None for a stand-in page
    without a browser, in tests)."""

    gui: viser.GuiApi
    scene: viser.SceneApi
    camera: viser.CameraHandle | None


@runtime_checkable
class PerPage(Protocol):
    """A panel with a part of its own on every page (its view settings): ``attach`` builds that
    part for ``page`` (under the app's lock) and returns it; the part then gets every
    ``Update`` after the shared panels, until the page closes."""

    def attach(self, page: Page) -> Panel: ...


@runtime_checkable
class TechnicalLabels(Protocol):
    """A page's part that draws technical labels in its page's scene (joint loads in N·m, the
    misalignment): demo mode turns them off for that page (``show_technical(False)``)."""

    def show_technical(self, on: bool) -> None: ...


class Guard:
    """True, in the thread that entered it, while Python sets control values, so their own
    callbacks ignore the change. viser runs the callbacks of a value set from Python at once in
    the setting thread, and a browser's events in its thread pool: a per-thread flag tells the
    two apart, so an event from a browser is never dropped as an echo while another thread is
    setting controls (a flag shared by all threads would drop it under concurrent edits)."""

    def __init__(self) -> None:
        self._local = threading.local()

    def __bool__(self) -> bool:
        return getattr(self._local, "depth", 0) > 0

    def __enter__(self) -> Guard:
        self._local.depth = getattr(self._local, "depth", 0) + 1
        return self

    def __exit__(self, *exc: object) -> None:
        self._local.depth -= 1
