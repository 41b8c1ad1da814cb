"""Undo and redo of the shared prototype: a bounded history of states, as plain data.

The app notes every change it applies (``note(old, new)``, under its lock); a change that
leaves the shared part of the state as it was (a refusal's message, a revision) is not a
step. Changes of the same control that follow each other within ``window_s`` (a slider
drag: many callbacks) make one step: the state before the first of them is kept. What a
step keeps is the whole ``PrototypeState`` (immutable, so keeping it is cheap): the design,
the pose, the body, ZFL, design A and following the shoulder; the per-page view (demo mode,
the camera, the workspace cloud) is no part of it. Undo and redo restore a kept state with a
new revision and no messages. Nothing here imports viser.
"""

from __future__ import annotations

import dataclasses
import time
from collections import deque
from collections.abc import Callable, Hashable
from dataclasses import replace
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from app.ui.state import PrototypeState

UNDO_STEPS = 200  # the most steps kept
COALESCE_S = 0.8  # changes of one control closer than this make one step, s
# the state's fields that are no part of a step: the counter, the messages, the motion of a
# movement's sample (a restored pose is held still)
_NOT_SHARED = ("revision", "messages", "motion_deg")


def change_key(old: PrototypeState, new: PrototypeState) -> Hashable | None:
    """What a change touched, the same for every callback of one control: the design keys, the
    joints and the other state fields that differ (None when nothing shared differs)."""
    keys: list[str] = []
    if new.design != old.design:
        keys += [
            f.name
            for f in dataclasses.fields(new.design)
            if f.compare and getattr(new.design, f.name) != getattr(old.design, f.name)
        ]
    pairs = zip(old.dtheta_deg, new.dtheta_deg, strict=True)
    joints = tuple(i for i, (a, b) in enumerate(pairs) if a != b)
    for f in dataclasses.fields(new):
        if f.name in (*_NOT_SHARED, "design", "dtheta_deg"):
            continue
        if getattr(new, f.name) != getattr(old, f.name):
            keys.append(f.name)
    if not keys and not joints:
        return None
    return (tuple(sorted(keys)), joints)


def restored(current: PrototypeState, kept: PrototypeState) -> PrototypeState:
    """``kept`` made the current state again: a new revision, no messages, held still."""
    return replace(kept, revision=current.revision + 1, messages={}, motion_deg=None)


class History:
    """The steps before (undo) and after (redo) the current state, at most ``limit`` each.

    ``note`` records a change; ``undo``/``redo`` return the state to apply (the caller applies
    it, and its ``note`` of that change is recognised and not recorded). Call them under one
    lock (the app's)."""

    def __init__(
        self,
        limit: int = UNDO_STEPS,
        window_s: float = COALESCE_S,
        clock: Callable[[], float] = time.monotonic,
    ):
        if limit < 1:
            raise ValueError(f"limit = {limit}: expected at least 1 step")
        self.limit = limit
        self.window_s = window_s
        self.clock = clock
        self._undo: deque[PrototypeState] = deque(maxlen=limit)
        self._redo: deque[PrototypeState] = deque(maxlen=limit)
        self._last: tuple[Hashable, float] | None = None  # the last step's key and time
        self._restoring: PrototypeState | None = None

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    @property
    def steps(self) -> tuple[int, int]:
        """(steps to undo, steps to redo)."""
        return len(self._undo), len(self._redo)

    def note(self, old: PrototypeState, new: PrototypeState) -> None:
        """Record the change ``old`` -> ``new``: a new step, or part of the last one (the same
        key within ``window_s`` of the last change); a new step clears the redo steps."""
        if new is self._restoring:  # our own undo or redo being applied
            self._restoring = None
            return
        key = change_key(old, new)
        if key is None:
            return
        now = self.clock()
        last = self._last
        if last is None or last[0] != key or now - last[1] > self.window_s or not self._undo:
            self._undo.append(old)
        self._redo.clear()
        self._last = (key, now)

    def undo(self, current: PrototypeState) -> PrototypeState:
        """The state before the last step (``current`` when there is none)."""
        return self._move(self._undo, self._redo, current)

    def redo(self, current: PrototypeState) -> PrototypeState:
        """The state the last undo left (``current`` when there is none)."""
        return self._move(self._redo, self._undo, current)

    def _move(
        self,
        source: deque[PrototypeState],
        target: deque[PrototypeState],
        current: PrototypeState,
    ) -> PrototypeState:
        if not source:
            return current
        target.append(current)
        self._last = None  # the next change starts a step of its own
        self._restoring = restored(current, source.pop())
        return self._restoring
