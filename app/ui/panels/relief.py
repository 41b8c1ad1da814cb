"""The shoulder relief maps (app.studies.relief_map) behind the workspace cloud's relief colouring
and demo mode's sentence: one per design, worked out in a background job (app/ui/jobs.py) with
a progress bar, kept for the last few designs and shared by every page.

A page asks with :meth:`ReliefMaps.request` and reads :meth:`ReliefMaps.current`: the map of the
design shown now, or None (being worked out; a map of another design is never returned). The job
runs until the map of the current design is known: a design changed while it works is worked
out next, in the same job. Listeners (``on_ready``) are called under the app's lock each time a
map is stored, so that the pages showing it redraw.
"""

from __future__ import annotations

from collections.abc import Callable

from app.core.errors import ExoProtoError
from app.design.design import Design
from app.studies import relief_map as rm
from app.ui.jobs import Jobs
from app.ui.state import AppContext

KEEP = 8  # maps kept (the last designs: going back to one shows its map at once)


class ReliefMaps:
    """The maps and their job; the progress bar is built in the current GUI container."""

    def __init__(self, ctx: AppContext, n: int = rm.POSES):
        self.ctx = ctx
        self.n = n
        self._maps: dict[Design, rm.ReliefMap] = {}
        self._errors: dict[Design, str] = {}
        self._working = False  # set and cleared under the lock (the job's own check)
        self._listeners: list[Callable[[], None]] = []
        self.h_bar = ctx.gui.add_progress_bar(0.0, visible=False, animated=True)
        self.jobs = Jobs()
        self.job = self.jobs.add(None, self.h_bar, lambda _error: None)

    def on_ready(self, listener: Callable[[], None]) -> None:
        """Call ``listener()`` (under the lock) each time a map is stored."""
        self._listeners.append(listener)

    def current(self) -> rm.ReliefMap | None:
        """The map of the current design, or None (not worked out yet)."""
        return self._maps.get(self.ctx.state.design)

    def error(self) -> str | None:
        """Why the current design has no map (its sample failed), or None."""
        return self._errors.get(self.ctx.state.design)

    def request(self) -> None:
        """Work out the current design's map unless it is known, failed or under way."""
        with self.ctx.lock:
            if self.current() is not None or self.error() is not None or self._working:
                return
            self.jobs.wait()  # a finished job's thread may still be closing its bar
            self._working = True
            self.job.start(tuple, self._work, lambda _result: None, name="exoproto-relief-map")

    def _work(self) -> None:
        while True:
            with self.ctx.lock:
                design = self.ctx.state.design
                if design in self._maps or design in self._errors:
                    self._working = False
                    return
            try:
                found: rm.ReliefMap | str = rm.relief_map(design, self.n, progress=self._progress)
            except ExoProtoError as exc:
                found = str(exc)
            except BaseException:
                with self.ctx.lock:
                    self._working = False
                raise
            with self.ctx.lock:
                self._store(design, found)

    def _progress(self, fraction: float) -> None:
        self.job.progress(fraction)

    def _store(self, design: Design, found: rm.ReliefMap | str) -> None:
        if isinstance(found, str):
            self._errors[design] = found
        else:
            self._maps[design] = found
            while len(self._maps) > KEEP:
                self._maps.pop(next(iter(self._maps)))
        for listener in self._listeners:
            listener()

    def busy(self) -> bool:
        return self._working

    def wait(self, timeout_s: float = 120.0) -> None:
        """Until no map is being worked out (tests, screenshots)."""
        self.jobs.wait(timeout_s)

    def close(self) -> None:
        self.jobs.close()
