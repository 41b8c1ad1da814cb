"""Undo and redo above the tabs, and the design link (Files tab).

Undo and redo step through the app's ``History`` (app/ui/history.py), one for the server: every
page shows the same state, and every control is set from it after a step (``sync="all"``).
viser 1.1.1 has no keyboard API, so a tiny script in an HTML element (an image's error handler,
as demo mode's address hook: viser inserts HTML without running ``<script>``) binds Ctrl+Z and
Ctrl+Shift+Z (or Ctrl+Y) to clicking the buttons, except while a text box has the focus (the
browser's own text undo), and gives the buttons their ``data-testid``s (viser has no way to set
one on a button).

The link (app/io/link.py) is shown as text with a "Copy link" button (both plain HTML: the
browser copies). Each page has its own "Open a link" box; a page opened with ``?design=...`` in
its address opens its Files tab and fills its box once (the hook above the tabs), which opens
the link: the design and pose in one undoable step.
A link that cannot be read leaves a note on that page and changes nothing.
"""

from __future__ import annotations

import html

import viser

from app.io.link import PARAM, LinkError, decode, encode
from app.ui.handles import set_value
from app.ui.history import History
from app.ui.panels.files import REPORT_LABEL
from app.ui.readouts.common import error_html
from app.ui.state import AppContext, Guard, Page, Update

UNDO_LABEL, REDO_LABEL = "↶ Undo", "Redo ↷"
OPEN_LABEL = "Open a link"

# Binds the keys once per page, and keeps the buttons' data-testids on them (viser may render a
# button anew). Ctrl+Z / Ctrl+Shift+Z / Ctrl+Y (Cmd on a Mac); a focused text box keeps them.
KEYS_HOOK_HTML = (
    '<img alt="" style="display:none" src="data:image/gif;base64,AA==" onerror="'
    "(function(){if(window.__exoKeys)return;window.__exoKeys=1;"
    f"var L={{undo:'{UNDO_LABEL}',redo:'{REDO_LABEL}',report:'{REPORT_LABEL}'}};"
    "function b(id){var e=document.querySelector('[data-testid='+id+']');if(e)return e;"
    "e=[].slice.call(document.querySelectorAll('button')).find(function(x){"
    "return x.textContent.trim()===L[id];});if(e)e.setAttribute('data-testid',id);return e;}"
    "function tag(){b('undo');b('redo');b('report');}tag();setInterval(tag,250);"
    "document.addEventListener('keydown',function(e){"
    "if(!(e.ctrlKey||e.metaKey)||e.altKey)return;var k=(e.key||'').toLowerCase();"
    "var id=k==='z'?(e.shiftKey?'redo':'undo'):(k==='y'&&!e.shiftKey?'redo':null);"
    "if(!id)return;var a=document.activeElement;"
    "if(a&&(a.tagName==='TEXTAREA'||a.isContentEditable||(a.tagName==='INPUT'&&"
    "!/^(checkbox|radio|button|range|submit|reset|file)$/i.test(a.type))))return;"
    'var t=b(id);if(t){e.preventDefault();t.click();}},true);})()">'
)

# A page opened with ?design= in its address: its Files tab opened (where the link's box and
# note are: viser builds a tab's content only while it is open; its tabs answer a pointer's
# press, not a click), then its "Open a link" box
# filled once with the address (React's own value setter, then an input event, as typing does).
LINK_TAB = "Files"
OPEN_HOOK_HTML = (
    '<img alt="" style="display:none" src="data:image/gif;base64,AA==" onerror="'
    f"(function(){{var q=new URLSearchParams(location.search).get('{PARAM}');"
    "if(q===null||window.__exoLinkUrl)return;window.__exoLinkUrl=1;var n=0;"
    "var t=setInterval(function(){n++;var l=[].slice.call(document.querySelectorAll('label'))"
    f".find(function(e){{return e.textContent.trim()==='{OPEN_LABEL}';}});"
    "var r=l&&l.closest('.mantine-Flex-root'),i=r&&r.querySelector('input');if(!i){"
    "var f=[].slice.call(document.querySelectorAll('[role=tab]')).find(function(e){"
    f"return e.textContent.trim()==='{LINK_TAB}';}});"
    "if(f&&f.getAttribute('aria-selected')!=='true')['pointerdown','pointerup'].forEach("
    "function(k){f.dispatchEvent(new PointerEvent(k,{bubbles:true,isPrimary:true}));});}"
    "else{clearInterval(t);"
    "var s=Object.getOwnPropertyDescriptor(HTMLInputElement.prototype,'value').set;"
    "s.call(i,location.href);i.dispatchEvent(new Event('input',{bubbles:true}));}"
    'if(n>150)clearInterval(t);},100);})()">'
)

# The link as text (its address resolved against the page's own, so the text is the whole
# link) and the button that copies it (the clipboard where the page may use it, else the
# selection and the copy command).
_COPY_JS = (
    "var a=this.parentNode.querySelector('a'),b=this;"
    "function ok(){b.textContent='Copied';setTimeout(function(){b.textContent='Copy link';},1500);}"
    "function sel(){var r=document.createRange();r.selectNodeContents(a);var s=getSelection();"
    "s.removeAllRanges();s.addRange(r);document.execCommand('copy');ok();}"
    "if(navigator.clipboard&&window.isSecureContext){navigator.clipboard.writeText(a.href)"
    ".then(ok,sel);}else{sel();}"
)
_WHOLE_LINK_JS = "var a=this.parentNode.querySelector('a');a.textContent=a.href;"


def link_html(token: str) -> str:
    """The link of ``token`` as text, with its "Copy link" button."""
    href = html.escape(f"?{PARAM}={token}")
    return (
        '<div data-testid="link-box" style="font-size:0.8em">'
        f'<button type="button" data-testid="copy-link" onclick="{_COPY_JS}" '
        'style="font:inherit;padding:2px 10px;margin:0 0 4px;cursor:pointer;border-radius:4px;'
        'border:1px solid #1971c2;background:#1971c2;color:#fff">Copy link</button><br>'
        f'<a data-testid="design-link" href="{href}" style="word-break:break-all">{href}</a>'
        '<img alt="" style="display:none" src="data:image/gif;base64,AA==" '
        f'onerror="{_WHOLE_LINK_JS}"></div>'
    )


class UndoPanel:
    """The undo and redo buttons (one row, above the tabs) and the keyboard hook."""

    def __init__(self, ctx: AppContext, history: History):
        self.ctx = ctx
        self.history = history
        gui = ctx.gui
        self.h_buttons = gui.add_button_group(
            "Changes",
            (UNDO_LABEL, REDO_LABEL),
            hint="Undo: Ctrl+Z; redo: Ctrl+Shift+Z (not while typing in a box). Pose, springs, "
            "body, design, an applied optimiser result and an opened link; shared by every page",
        )
        self.h_buttons.on_click(self._clicked)
        gui.add_html(KEYS_HOOK_HTML + OPEN_HOOK_HTML)

    def _clicked(self, event: viser.GuiEvent) -> None:
        if event.target.value == UNDO_LABEL:
            self.undo()
        else:
            self.redo()

    def undo(self) -> None:
        """Back one step (nothing when there is none)."""
        with self.ctx.lock:
            if self.history.can_undo:
                self.ctx.apply(self.history.undo, sync="all")

    def redo(self) -> None:
        """Forward one step undone (nothing when there is none)."""
        with self.ctx.lock:
            if self.history.can_redo:
                self.ctx.apply(self.history.redo, sync="all")

    def update(self, u: Update) -> None:
        pass

    def close(self) -> None:
        pass


class LinkPanel:
    """The shared link (Files tab); ``attach`` gives each page its own "Open a link" box."""

    def __init__(self, ctx: AppContext):
        self.ctx = ctx
        gui = ctx.gui
        self.h_folder = gui.add_folder("Design link")
        with self.h_folder:
            gui.add_markdown(
                "A link holding this design and pose: opened on any ExoProto server it shows "
                "them (one step, Ctrl+Z goes back)."
            )
            self.h_link = gui.add_html("")
        self.token = ""

    def attach(self, page: Page) -> LinkView:
        return LinkView(self, page)

    def update(self, u: Update) -> None:
        token = encode(u.new.design, u.new.dtheta_deg)
        if token != self.token:
            self.token = token
            self.h_link.content = link_html(token)

    def open(self, text: str) -> str | None:
        """Show the design and pose of the link ``text`` (one step); the reason if it was
        refused (then nothing changed)."""
        try:
            design, pose = decode(text, catalogue=self.ctx.state.design.catalogue)
        except LinkError as exc:
            return f"This link was not opened: {exc}. Nothing was changed."
        self.ctx.apply(lambda s: s.with_design(design).with_pose(pose), sync="all")
        return None

    def close(self) -> None:
        pass


class LinkView:
    """One page's "Open a link" box and its note, in the shared folder."""

    def __init__(self, panel: LinkPanel, page: Page):
        self.panel = panel
        self._guard = Guard()
        with panel.h_folder:
            self.h_open = page.gui.add_text(
                OPEN_LABEL, "", hint="Paste a design link here (or open the page with it)"
            )
            self.h_open.on_update(self._open_cb)
            self.h_note = page.gui.add_html(error_html(None, "link-note"))

    def _open_cb(self, _event: viser.GuiEvent) -> None:
        text = self.h_open.value.strip()
        if self._guard or not text:
            return
        error = self.panel.open(text)
        if error is None:
            with self._guard:
                set_value(self.h_open, "")
            self.h_note.content = error_html(None, "link-note", ok="Opened the link's design.")
        else:
            self.h_note.content = error_html(error, "link-note")

    def update(self, u: Update) -> None:
        pass

    def close(self) -> None:
        pass
