"""A demo others can join (issue 28, item 5): the access key, the host rule, and a follower's
changes refused by the server, through viser's own protocol (websocket clients as
benchmarks/bench_followers.py's: a page as the browser speaks it, with no browser)."""

from __future__ import annotations

import asyncio
import base64
import concurrent.futures
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
import viser

from app import Design
from app.core.errors import InputError
from app.ui import access_key
from app.ui.access import READ_ONLY_TEXT, WRONG_KEY_TEXT
from app.ui.access_key import checked_key, key_matches, needs_key, new_key
from app.ui.panels.demo import DemoView
from app.ui.panels.hand import GIZMO_NAME
from app.ui.server import PrototypeApp

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "benchmarks"))
import bench_followers as bf  # noqa: E402

KEY = "presenter-key-0123456789"


# ---- the key and the host rule ---------------------------------------------------------------
@pytest.mark.parametrize("host", ["127.0.0.1", "localhost", "LOCALHOST", "::1", "[::1]", " ::1 "])
def test_loopback_needs_no_key(host):
    assert not needs_key(host)


@pytest.mark.parametrize("host", ["0.0.0.0", "192.168.1.20", "::", "exo-demo.local", "127.0.0.2"])
def test_any_other_host_needs_a_key(host):
    assert needs_key(host)


def test_a_new_key_is_32_url_safe_characters_of_24_random_bytes_each_time_another():
    keys = {new_key() for _ in range(50)}
    assert len(keys) == 50  # 192 random bits: a repeat would be a broken generator
    for key in keys:
        assert len(key) == 32 and re.fullmatch(r"[A-Za-z0-9_-]{32}", key)
        assert len(base64.urlsafe_b64decode(key)) == 24  # independent decoding of the token
        assert checked_key(key) == key


@pytest.mark.parametrize(
    "key", ["short", "x" * 15, "has space in it here", "slash/in/the/key/123", "é" * 20, ""]
)
def test_a_key_too_short_or_not_url_safe_is_refused_naming_the_flag_and_the_rule(key):
    with pytest.raises(InputError) as exc:
        checked_key(key)
    assert str(exc.value) == (
        f"--key = {key!r} is invalid: expected at least 16 characters of A-Z, a-z, 0-9, _ and -"
    )


def test_keys_are_compared_in_constant_time(monkeypatch):
    calls = []
    real = access_key.hmac.compare_digest

    def spy(a, b):
        calls.append((a, b))
        return real(a, b)

    monkeypatch.setattr(access_key.hmac, "compare_digest", spy)
    assert key_matches(KEY, KEY)
    assert not key_matches(KEY, KEY[:-1])  # a prefix
    assert not key_matches(KEY, KEY + "x")
    assert not key_matches(KEY, "")
    assert not key_matches(KEY, KEY.upper())
    assert len(calls) == 5 and calls[0] == (KEY.encode(), KEY.encode())


# ---- the pages: a presenter and a follower on a keyed server ---------------------------------
def _send(ws, uuid: str, value) -> object:
    return ws.send(
        bf.encode({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})
    )


async def _pages(app: PrototypeApp) -> None:
    url = f"ws://127.0.0.1:{app.server.get_port()}"
    presenter, follower = bf.Page(0), bf.Page(1)
    pws, ptask = await bf.connect(url, presenter)
    fws, ftask = await bf.connect(url, follower)
    try:
        for p in (presenter, follower):
            await bf.until(lambda p=p: p.key_box and p.access_html, 30, "the key box")
        await bf.until(lambda: bf.read_only(follower), 30, "the follower's marker")
        assert READ_ONLY_TEXT in follower.html[follower.access_html]
        await _send(pws, presenter.key_box, KEY)
        await bf.until(lambda: bf.edits(presenter), 30, "the presenter's page to edit")
        ids = sorted(app.access.pages)
        assert [app.access.presenter(i) for i in ids] == [True, False]
        # the follower's page is in demo mode, the presenter's not; the follower's hides the
        # hand's gizmo under a hidden node of its own, the presenter's has removed its own
        assert [app.page(i).part(DemoView).on for i in ids] == [False, True]
        assert [[h.name for h in app.access.pages[i].hidden] for i in ids] == [[], [GIZMO_NAME]]
        assert not app.access.pages[ids[1]].hidden[0].visible

        r4 = sorted(u for lbl, u in presenter.sliders.items() if lbl.startswith("Δθ4"))[0]
        rev, refused = app.state.revision, app.access.refused
        # a follower's change: a slider, a wrong key, an upload; none applied nor echoed
        await _send(fws, r4, 20.0)
        await _send(fws, follower.key_box, "not-the-key-0123456789")
        await fws.send(
            bf.encode(
                {
                    "type": "FileTransferStartUpload",
                    "source_component_uuid": r4,
                    "transfer_uuid": "t",
                    "filename": "design.json",
                    "mime_type": "application/json",
                    "part_count": 1,
                    "size_bytes": 2,
                }
            )  # fmt: skip
        )
        await bf.until(lambda: WRONG_KEY_TEXT in follower.html[follower.access_html], 10, "note")
        await asyncio.sleep(1.0)
        assert app.state.revision == rev and app.state.dtheta_deg[4] == 0.0
        assert app.pose.h_joints[4].value == 0.0  # viser never applied it
        assert presenter.values[r4] == 0.0  # nor sent it to the other page
        assert app.access.refused == refused + 2  # the slider and the upload; the key box passed
        assert bf.read_only(follower) and not app.access.presenter(ids[1])

        # the presenter's change: applied, and the follower follows
        await _send(pws, r4, 20.0)
        await bf.until(lambda: follower.revision == rev + 1, 10, "the follower's readout")
        assert app.state.dtheta_deg[4] == 20.0 and follower.values[r4] == 20.0

        # a follower's undo (the shared history's button, what its Ctrl+Z clicks): refused too
        from app.ui.panels.share import UNDO_LABEL

        rev, refused = app.state.revision, app.access.refused
        await _send(fws, app.undo.h_buttons._impl.uuid, UNDO_LABEL)
        await asyncio.sleep(1.0)
        assert app.state.revision == rev and app.state.dtheta_deg[4] == 20.0
        assert app.access.refused == refused + 1 and app.history.can_undo
        await _send(pws, app.undo.h_buttons._impl.uuid, UNDO_LABEL)  # the presenter's: applied
        await bf.until(lambda: app.state.dtheta_deg[4] == 0.0, 10, "the presenter's undo")
    finally:
        for ws, task in ((pws, ptask), (fws, ftask)):
            await ws.close()
            task.cancel()


def _run(coro):
    """``asyncio.run(coro)`` in a thread of its own: the browser tests' session (playwright)
    keeps an event loop running in the main thread, and asyncio.run refuses to nest."""
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, coro).result(timeout=300)


def test_a_followers_changes_are_refused_and_it_follows_the_presenter():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = PrototypeApp(server, Design.paper(), key=KEY)
    try:
        _run(_pages(app))
    finally:
        app.close()


async def _one_page(app: PrototypeApp) -> list[str]:
    page = bf.Page(0)
    ws, task = await bf.connect(f"ws://127.0.0.1:{app.server.get_port()}", page)
    r4 = sorted(u for lbl, u in page.sliders.items() if lbl.startswith("Δθ4"))[0]
    await _send(ws, r4, 15.0)
    await bf.until(lambda: app.state.dtheta_deg[4] == 15.0, 10, "the change")
    await ws.close()
    task.cancel()
    return [c for c in page.html.values() if "data-exo-own" in c]


def test_without_a_key_every_page_edits_and_has_no_marker():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = PrototypeApp(server, Design.paper())
    try:
        assert _run(_one_page(app)) == []  # no access element at all
        assert app.access.pages == {} and app.access.refused == 0
    finally:
        app.close()


def test_a_bad_key_is_refused_before_a_server_starts():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        with pytest.raises(InputError, match="--key = 'abc' is invalid"):
            PrototypeApp(server, Design.paper(), key="abc")
    finally:
        server.stop()


# ---- the command line ------------------------------------------------------------------------
def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("0.0.0.0", 0))
        return s.getsockname()[1]


def test_serve_on_all_interfaces_prints_a_new_key_with_the_presenters_url():
    port = _free_port()
    env = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "app", "serve", "--host", "0.0.0.0", "--port", str(port)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env, cwd=REPO,
    )  # fmt: skip
    lines: list[str] = []
    try:
        t0 = time.perf_counter()
        assert proc.stdout is not None
        while not any(line.startswith("followers") for line in lines):
            line = proc.stdout.readline()
            assert line and time.perf_counter() - t0 < 120, "".join(lines)
            lines.append(line.rstrip("\n"))
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    presenter = next(line for line in lines if line.startswith("presenter"))
    match = re.fullmatch(
        rf"presenter \(can edit\): http://127\.0\.0\.1:{port}/\?key=([A-Za-z0-9_-]{{32}})",
        presenter,
    )
    assert match, lines
    assert f"followers (view only): http://127.0.0.1:{port}" in lines


def test_serve_refuses_a_short_key_as_one_line():
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.run(
        [sys.executable, "-m", "app", "serve", "--host", "0.0.0.0", "--key", "abc"],
        capture_output=True, text=True, timeout=60, env=env, cwd=REPO,
    )  # fmt: skip
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr == (
        "error: --key = 'abc' is invalid: expected at least 16 characters of A-Z, a-z, 0-9, _ "
        "and -\n"
    )


# ---- followers in demo mode: the wearer's figures off the update path ------------------------
def _shoulder_pct(html: str) -> str:
    m = re.search(r'data-testid="demo-shoulder-pct"[^>]*>([^<]*)<', html)
    assert m, "demo-shoulder-pct not in the figures"
    return m.group(1)


def test_many_demo_pages_take_one_figure_computation_off_the_update_path(monkeypatch):
    import threading

    import numpy as np
    from helpers_ui import running_app

    from app.ui.panels import demo as demo_module
    from app.wearer import wearer_report

    calls: list[str] = []
    real = demo_module.wearer_figures

    def counted(*args, **kwargs):
        calls.append(threading.current_thread().name)
        return real(*args, **kwargs)

    monkeypatch.setattr(demo_module, "wearer_figures", counted)
    with running_app() as app:
        views = [app.open_page().part(DemoView) for _ in range(5)]
        with app.lock:
            for v in views:
                v.show(True)
        assert calls == [threading.current_thread().name]  # the first page's; cached for the rest
        calls.clear()
        pose = (0.0, -10.0, 30.0, 20.0, -40.0, -80.0)
        app.apply(lambda s: s.with_pose(pose))
        deadline = time.perf_counter() + 30
        doc = wearer_report(Design.paper(), np.radians(pose))  # the Wearer tab's reading
        un = doc["shoulder_moment_nmm"]["unassisted"][0]
        so = doc["shoulder_moment_nmm"]["springs_only"][0]
        want = f"{100.0 * (1.0 - so / un):.0f}%"
        while time.perf_counter() < deadline:
            with app.lock:
                shown = {_shoulder_pct(v.h_figures.content) for v in views}
            if shown == {want}:
                break
            time.sleep(0.05)
        assert shown == {want}  # every page, the new pose's figure
        assert calls == ["exo-demo"]  # once, in the worker: never in the applying thread
