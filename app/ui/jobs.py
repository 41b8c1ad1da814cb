"""Background jobs behind a panel's buttons: a long computation (a design study, a population
check) runs in a worker thread while the page stays live, with a progress bar under its button
and its error, if any, in plain words next to it.

A panel makes one :class:`Jobs` (one job at a time: while one runs, every button of the panel
that starts a job is disabled) and one :class:`Job` per button::

    self.jobs = Jobs()
    self.map_job = self.jobs.add(button, bar, error_next_to(message_html, "study-error"))
    ...
    self.map_job.start(prepare, work, done, name="exoproto-study")

``prepare()`` runs at once, in the caller's thread: it checks the request and returns the
arguments of ``work`` (an app error refuses the request: its text next to the button, nothing
runs). ``work(*args)`` runs in the worker thread and returns a result; ``done(result)`` then
shows it (still in the worker thread, after the bar is hidden). An app error from ``work`` is
shown next to the button and ``done`` is not called. Where the error goes is the job's
``show_error(text)`` (None: the request was accepted; clear it), usually
:func:`error_next_to` an HTML element under the button.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import viser

from app.core.errors import ExoProtoError
from app.ui.handles import set_value
from app.ui.readouts.common import error_html

if TYPE_CHECKING:  # viser 1.1.1 exports the bar's handle type from no public module
    from viser._gui_handles import GuiProgressBarHandle

ShowError = Callable[[str | None], None]  # shows a refusal or failure; None clears it

START_PERCENT = 2.0  # the bar as a job starts (viser's bar is 0..100)


def error_next_to(message: viser.GuiHtmlHandle, testid: str) -> ShowError:
    """Errors shown in ``message`` as ``error_html(text, testid)`` (an empty element: none)."""

    def show(error: str | None) -> None:
        message.content = error_html(error, testid)

    return show


class Jobs:
    """The jobs of one panel: one at a time."""

    def __init__(self) -> None:
        self._thread: threading.Thread | None = None
        self._jobs: list[Job] = []

    def add(
        self,
        button: viser.GuiButtonHandle | None,
        bar: GuiProgressBarHandle,
        show_error: ShowError,
        errors: tuple[type[Exception], ...] = (ExoProtoError,),
    ) -> Job:
        """A job started by ``button`` (None: by the panel itself), its progress on ``bar``,
        its refusals and failures (the exceptions ``errors``) given to ``show_error``."""
        job = Job(self, button, bar, show_error, errors)
        self._jobs.append(job)
        return job

    def busy(self) -> bool:
        """True while a job of this panel runs."""
        return self._thread is not None and self._thread.is_alive()

    def wait(self, timeout_s: float = 120.0) -> None:
        """Wait for the running job, if any, to finish (tests, screenshots)."""
        th = self._thread
        if th is not None:
            th.join(timeout=timeout_s)

    def close(self, timeout_s: float = 30.0) -> None:
        th = self._thread
        if th is not None and th is not threading.current_thread():
            th.join(timeout=timeout_s)

    def _running(self, on: bool, bar: GuiProgressBarHandle) -> None:
        for job in self._jobs:
            if job.button is not None:
                job.button.disabled = on
        set_value(bar, START_PERCENT)
        bar.visible = on


class Job:
    """One button's job (see the module's docstring)."""

    def __init__(
        self,
        jobs: Jobs,
        button: viser.GuiButtonHandle | None,
        bar: GuiProgressBarHandle,
        show_error: ShowError,
        errors: tuple[type[Exception], ...],
    ) -> None:
        self.jobs, self.button, self.bar, self.say, self.errors = (
            jobs, button, bar, show_error, errors,
        )  # fmt: skip

    def progress(self, fraction: float) -> None:
        """Advance the bar to ``fraction`` (0..1) of the work."""
        set_value(self.bar, 5.0 + 95.0 * fraction)

    def chunk_map(self) -> Callable[[Callable, list, dict], list]:
        """A chunk runner for app.studies.study / population (their ``map_chunks`` hook): the
        chunks one after the other in this thread, each advancing the bar."""

        def run(fn: Callable, chunks: list, shared: dict) -> list:
            out = []
            for k, chunk in enumerate(chunks):
                out.append(fn(chunk, parallel=True, **shared))
                self.progress((k + 1) / len(chunks))
            return out

        return run

    def start(
        self,
        prepare: Callable[[], tuple],
        work: Callable[..., Any],
        done: Callable[[Any], None],
        name: str,
    ) -> bool:
        """Check the request (``prepare``), then run ``work`` in a worker thread and ``done``
        with its result. False when refused: a job is running, or ``prepare`` raised an app
        error (shown next to the button)."""
        if self.jobs.busy():
            return False
        try:
            args = prepare()
        except self.errors as exc:
            self.say(str(exc))
            return False
        self.say(None)
        self.jobs._running(True, self.bar)
        th = threading.Thread(target=self._run, args=(work, args, done), name=name, daemon=True)
        self.jobs._thread = th
        th.start()
        return True

    def _run(self, work: Callable[..., Any], args: tuple, done: Callable[[Any], None]) -> None:
        try:
            result = work(*args)
        except self.errors as exc:
            self.say(str(exc))
            return
        finally:
            self.jobs._running(False, self.bar)
        done(result)
