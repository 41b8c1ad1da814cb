"""What a page receives for one joint change: counted, not timed (benchmarks/bench_latency.py
times it). A real ViserServer and a websocket client in its place of a browser, reading viser
1.1.1's wire format (zstd-compressed msgpack); the messages are told apart by the data-testid
in their HTML, the page's own markup.

Coalescing in viser's buffer can only lower the counts, so the bounds cannot flake on a busy
machine; the wait is on the status's new revision, then on the wearer's worker (which shows
the new pose in the Wearer tab), never on a fixed time for the change itself.
"""

from __future__ import annotations

import re
import time

import msgspec
import pytest
import viser
import zstandard
from helpers_ui import running_app
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from app import Design
from app.ui.handles import set_value

PAPER = Design.paper()
TESTID = re.compile(r'data-testid="([\w-]+)"')
REVISION = re.compile(r'data-revision="(\d+)"')


def _decode(frame: bytes) -> list[dict]:
    n_inner = int.from_bytes(frame[0:8], "little")
    n_comp = int.from_bytes(frame[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(frame[16 : 16 + n_comp], n_inner)
    return list(msgspec.msgpack.decode(inner)["messages"])


class Page:
    """A websocket client where a browser would be: the messages it has been sent."""

    def __init__(self, port: int):
        self.ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"])  # type: ignore[list-item]  # a subprotocol is a str
        self.drain()

    def drain(self, quiet_s: float = 0.5, until=None, timeout_s: float = 20.0) -> list[dict]:
        """Messages until ``until(messages so far)`` holds (if given) and then none for
        ``quiet_s``."""
        got: list[dict] = []
        deadline = time.monotonic() + timeout_s
        done = until is None
        while time.monotonic() < deadline:
            try:
                frame = self.ws.recv(timeout=quiet_s)
            except TimeoutError:
                if done:
                    return got
                continue
            except ConnectionClosed:
                break
            if isinstance(frame, bytes):
                got.extend(_decode(frame))
            done = done or until(got)
        raise AssertionError(f"no quiet page within {timeout_s} s: {len(got)} messages")

    def close(self) -> None:
        self.ws.close()


def _gui_updates(msgs: list[dict]) -> list[dict]:
    return [m for m in msgs if m.get("type") == "GuiUpdateMessage"]


def _html_ids(msgs: list[dict]) -> list[str]:
    """The first data-testid of each HTML update (``?`` for HTML without one)."""
    out = []
    for m in _gui_updates(msgs):
        content = m["updates"].get("content")
        if content is not None:
            found = TESTID.search(content)
            out.append(found.group(1) if found else "?")
    return out


def _revision(msgs: list[dict]) -> int:
    """The newest revision the status shows in ``msgs`` (-1: none)."""
    contents = [m["updates"].get("content", "") for m in _gui_updates(msgs)]
    return max((int(r) for c in contents for r in REVISION.findall(c)), default=-1)


@pytest.fixture
def page_on_app():
    with running_app(PAPER) as proto:
        page = Page(proto.server.get_port())
        try:
            yield proto, page
        finally:
            page.close()


def _move_r4(proto, page: Page, value: float) -> list[dict]:
    """R4's slider set as a browser's drag sets it; what the page is sent for it."""
    rev = proto.state.revision
    set_value(proto.pose.h_joints[4], value)  # runs the slider's callback, as a browser's edit
    assert proto.state.dtheta_deg[4] == value
    proto.wearer.wait()  # the Wearer tab's worker has shown the pose
    return page.drain(until=lambda got: _revision(got) > rev)


# What an R4 change must show: the live readouts above and below the tabs (the summary
# sentence, the torque and spring tables, the status with its revision), the link that carries
# the pose (Files: panels/share.py), and the Wearer tab's relief table and muscles: viser 1.1.1
# does not tell the server which tab a page has open, so those follow the pose even while
# hidden. Nothing else: no other tab's HTML.
R4_CHANGE_HTML = {"summary", "torques", "springs", "status", "link-box", "wearer", "wearer-muscles"}
# Those, and R4's slider value sent back to every page twice (app/ui/panels/pose.py,
# ``_resend``: the value one bit off, then the value, so that the sender gets it too).
MAX_GUI_UPDATES = len(R4_CHANGE_HTML) + 2


def test_one_joint_change_sends_only_the_readouts_that_change(page_on_app):
    proto, page = page_on_app
    for value in (20.0, 21.5, -5.0):
        msgs = _move_r4(proto, page, value)
        ids = _html_ids(msgs)
        assert len(ids) == len(set(ids)), ids  # each readout once
        assert set(ids) == R4_CHANGE_HTML, ids
        gui = _gui_updates(msgs)
        assert len(gui) <= MAX_GUI_UPDATES, [sorted(m["updates"]) for m in gui]
        assert all(set(m["updates"]) <= {"content", "value"} for m in gui), gui


def test_the_same_value_again_sends_no_readout(page_on_app):
    proto, page = page_on_app
    _move_r4(proto, page, 20.0)
    rev = proto.state.revision
    proto.apply(lambda s: s.with_joint(4, 20.0))  # a new revision, the same numbers
    msgs = page.drain(until=lambda got: _revision(got) > rev)
    assert _html_ids(msgs) == ["status"]
