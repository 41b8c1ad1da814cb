"""Who may change the shared prototype: a presenter who knows the server's access key, and
the pages that follow read-only.

On a loopback host every page edits and nothing here runs. A server on any other host (a
demo room's network) has an access key: a page edits once it has shown the key (its address
has ``?key=KEY``: the presenter); every other page follows read-only, in demo mode. It sees
every change (the scene and the panel are shared), and can change nothing and upload nothing.

How a page shows its key: a script in an HTML element of its own (an image's error handler,
as the demo's ``?demo=1``: viser inserts HTML without running ``<script>``) reads ``?key=``
and types it into a text box of that page's own, hidden; the server compares it with its key
in constant time. Clicking cannot forge it: the key is the secret.

How a follower is stopped, twice:
- in its page: the same script swallows the user's input events on the panel's controls
  while the page shows the ``read-only`` marker, and a style sheet greys them out;
- on the server, which trusts no page: every message from a page that has not shown the key
  is dropped at viser's message dispatch (``guard``), before viser applies a control's new
  value or echoes it to the other pages (a refusal in the app's callbacks would come after
  both), except its camera (its own view), the replies to the server's render and download
  requests, and its key box. viser 1.1.1 has no public hook at that point: ``guard`` wraps
  the private ``_handle_incoming_message`` of the server's and of each page's connection,
  and the key box's message is told by the box's private ``_impl.uuid``.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Coroutine, Sequence
from dataclasses import dataclass, field
from typing import Any

import viser
from viser import _messages

from app.ui.access_key import KEY_LABEL, checked_key, key_matches
from app.ui.pages import PageView

READ_ONLY_TEXT = "View only: the presenter controls this page"
WRONG_KEY_TEXT = "the key in this page's address is not this server's"

# What a follower's page may send: its camera (its own view), the replies to the server's
# render and download requests, its local storage's answers. Every other message is a change.
FOLLOWER_MESSAGES: tuple[type, ...] = (
    _messages.ViewerCameraMessage,
    _messages.GetRenderResponseMessage,
    _messages.FileTransferPartAck,
)
_STORAGE_REPLY = getattr(_messages, "LocalStorageGetItemResponseMessage", None)
if _STORAGE_REPLY is not None:
    FOLLOWER_MESSAGES = (*FOLLOWER_MESSAGES, _STORAGE_REPLY)

# The controls a follower's own page leaves alone (its folders and tabs still open: they
# change nothing shared), in viser 1.1.1's markup.
_CONTROLS = (
    "input,textarea,select,[role=slider],[role=switch],[role=checkbox],[role=combobox],"
    ".mantine-Slider-root,.mantine-Button-root,.mantine-SegmentedControl-root"
)
_EVENTS = (
    "pointerdown", "mousedown", "touchstart", "click", "dblclick", "keydown", "beforeinput",
    "input", "change", "paste", "drop", "wheel",
)  # fmt: skip
# One script per page, run once. It swallows the user's own (trusted) events on the controls
# (but the page's own view controls, whose ids the element lists in data-exo-own) while the
# page shows the read-only marker (window.__exoGuardOff lifts that, for the test
# that sends a change past it to see the server refuse it), and types ?key= into the page's
# key box (a script's events are not trusted: they pass). Once the page has become the
# presenter (the marker gone), a ?demo=1 in its address ticks its demo switch, which a
# follower's page had ticked and the presenter's change of role unticked.
KEY_HOOK_JS = (
    "(function(){if(window.__exoAccess)return;window.__exoAccess=1;"
    "var ro=function(){return document.querySelector('[data-testid=read-only]');};"
    f"var C='{_CONTROLS}';"
    "var own=function(t){var o=document.querySelector('[data-exo-own]');"
    "return !!o&&o.getAttribute('data-exo-own').split(' ').indexOf(t.id||t.htmlFor)>=0;};"
    "var stop=function(e){var t=e.target;if(!e.isTrusted||window.__exoGuardOff||!ro()||"
    "!t||!t.closest||!t.closest(C)||own(t))return;"
    "e.preventDefault();e.stopImmediatePropagation();};"
    "['" + "','".join(_EVENTS) + "'].forEach(function(n){"
    "window.addEventListener(n,stop,{capture:true,passive:false});});"
    "var q=new URLSearchParams(location.search),k=q.get('key'),d=q.get('demo');if(!k)return;"
    "var lab=function(s){return [].slice.call(document.querySelectorAll('label'))"
    ".find(function(e){return e.textContent.trim()===s;});};"
    "var n=0,sent=0,t=setInterval(function(){n++;if(n>300){clearInterval(t);return;}"
    f"if(!sent){{var l=lab('{KEY_LABEL}'),r=l&&l.closest('.mantine-Flex-root'),"
    "i=r&&r.querySelector('input');if(!i)return;"
    "Object.getOwnPropertyDescriptor(HTMLInputElement.prototype,'value').set.call(i,k);"
    "i.dispatchEvent(new Event('input',{bubbles:true}));sent=1;return;}"
    "if(ro())return;clearInterval(t);if(d!=='1')return;"
    "var s=lab('Demo mode'),b=s&&document.getElementById(s.htmlFor);"
    "if(b&&!b.checked)b.click();},100);})()"
)
HOOK_HTML = (
    '<img alt="" style="display:none" src="data:image/gif;base64,AA==" onerror="'
    + KEY_HOOK_JS
    + '">'
)
# A follower's controls, greyed (its page's script swallows the input itself), and the hint on
# dragging the hand gone (its page hides the hand's gizmo).
READ_ONLY_CSS = (
    "<style>"
    + ",".join(f"body:has([data-testid=read-only]) {c}" for c in _CONTROLS.split(","))
    + "{opacity:0.6;cursor:not-allowed !important}"
    + 'div:has(> [data-testid="reach"]){display:none !important}</style>'
)
MARKER_STYLE = (
    "padding:6px 10px;margin:2px 0;border-radius:6px;background:#fff4e6;color:#7a3e00;"
    "font-size:0.85em;font-weight:600"
)


@dataclass
class AccessPage:
    """One page's part of the access: its key box and its HTML element (the script, and on a
    follower's page the read-only marker); ``own``: what a follower's page may still set."""

    page: PageView
    key_box: viser.GuiTextHandle
    element: viser.GuiHtmlHandle
    own: frozenset[str]  # the uuids of the page's key box and its own view controls
    presenter: bool = False
    hidden: list[viser.SceneNodeHandle] = field(default_factory=list)  # see Access.hide


GuiHandle = viser.GuiInputHandle[Any]
Handler = Callable[[Any, Any], Coroutine[Any, Any, None]]


class Access:
    """The server's access key (None: every page edits) and its pages' roles.

    ``show_demo(page, on)`` turns a page's demo mode on or off (called under ``lock``); the
    app passes its own. ``hide``: the names of shared scene nodes a follower's page hides
    (the hand's gizmo, whose drag the server would drop), each under a hidden node of the
    page's own of the same name (viser 1.1.1 shows a page's own variant of a name over the
    shared one, and the shared one again, up to date, once the page's is removed).
    ``refused`` counts the messages dropped from followers."""

    def __init__(
        self,
        key: str | None,
        lock: threading.RLock,
        show_demo: Callable[[PageView, bool], None],
        hide: Sequence[str] = (),
    ):
        self.key = None if key is None else checked_key(key)
        self.lock = lock
        self.show_demo = show_demo
        self.hide = tuple(hide)
        self.pages: dict[int, AccessPage] = {}  # client id -> its part
        self.refused = 0

    @property
    def keyed(self) -> bool:
        return self.key is not None

    def presenter(self, client_id: int) -> bool:
        """Whether the page of ``client_id`` may change the prototype."""
        if self.key is None:
            return True
        part = self.pages.get(client_id)
        return part is not None and part.presenter

    def allows(self, client_id: int, message: object) -> bool:
        """Whether ``message`` from the page of ``client_id`` reaches viser's handlers."""
        if self.presenter(client_id) or isinstance(message, FOLLOWER_MESSAGES):
            return True
        part = self.pages.get(client_id)
        return (
            part is not None
            and isinstance(message, _messages.GuiUpdateMessage)
            and message.uuid in part.own  # its key box, its own view (demo mode)
            and set(message.updates) == {"value"}
        )

    def guard(self, interface: object, counted: bool = False) -> None:
        """Drop the messages ``allows`` refuses before ``interface`` (the server's websocket
        server, or one page's connection) hands them to viser's handlers. viser hands every
        message to both: the server's (``counted``) counts the refusals."""
        if self.key is None:
            return
        inner: Handler = interface._handle_incoming_message  # type: ignore[attr-defined]

        async def handle(client_id: Any, message: Any) -> None:
            if self.allows(int(client_id), message):
                await inner(client_id, message)
            elif counted:
                self.refused += 1

        interface._handle_incoming_message = handle  # type: ignore[attr-defined]

    def guard_server(self, server: viser.ViserServer) -> None:
        """Guard the messages to the shared GUI and scene (one call, when the app starts)."""
        self.guard(server._websock_server, counted=True)

    def open(
        self, client: viser.ClientHandle, page: PageView, own: Sequence[GuiHandle] = ()
    ) -> None:
        """A new page: its key box and script; it follows (demo on, the marker) until it shows
        the key. ``own``: the controls of the page's own view (in its GUI: they change nothing
        shared) that a follower may still set. Call under the lock."""
        if self.key is None:
            return
        self.guard(client._websock_connection)
        box = page.gui.add_text(KEY_LABEL, initial_value="", order=-2.0)
        element = page.gui.add_html("", order=-1.0)
        uuids = frozenset(h._impl.uuid for h in (box, *own))
        part = AccessPage(page, box, element, uuids)
        self.pages[client.client_id] = part
        box.on_update(lambda _e: self._key_given(part))
        self._show(part)

    def close(self, client_id: int) -> None:
        self.pages.pop(client_id, None)

    def _key_given(self, part: AccessPage) -> None:
        assert self.key is not None
        given = str(part.key_box.value)
        with self.lock:
            if part.presenter or not given:
                return
            part.presenter = key_matches(self.key, given)
            self._show(part, wrong=not part.presenter)

    def _show(self, part: AccessPage, wrong: bool = False) -> None:
        """The page's element for its role, and its demo mode (a follower's is on)."""
        # the key box's row is hidden on every page (viser 1.1.1: a row is a div whose Flex
        # child holds the label column, whose label is for the box's uuid)
        uuid = part.key_box._impl.uuid
        hide = f'<style>div:has(> .mantine-Flex-root label[for="{uuid}"]){{display:none}}</style>'
        own = " ".join(sorted(part.own))
        html = HOOK_HTML + hide + f'<span hidden data-exo-own="{own}"></span>'
        if not part.presenter:
            note = f" ({WRONG_KEY_TEXT})" if wrong else ""
            html += (
                f'<div data-testid="read-only" role="status" style="{MARKER_STYLE}">'
                f"{READ_ONLY_TEXT}{note}</div>{READ_ONLY_CSS}"
            )
        part.element.content = html
        if not part.presenter and not part.hidden:
            part.hidden = [part.page.scene.add_frame(n, show_axes=False, visible=False)
                           for n in self.hide]  # fmt: skip
        elif part.presenter:
            for h in part.hidden:
                h.remove()
            part.hidden = []
        if not wrong:
            self.show_demo(part.page, not part.presenter)
