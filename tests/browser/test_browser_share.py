"""Undo, redo and the design link (issue 28 items 2 and 3), in headless Chromium.

Two pages on one server undo and redo each other's changes with the buttons and with Ctrl+Z /
Ctrl+Shift+Z (not while a text box has the focus); after each step both pages show the state
in use, their boxes, sliders and torque cells (the cells against an independent evaluate). The
link read from one page opens the same design and pose on a fresh server, as one undoable
step; a tampered or malformed link leaves a note and changes nothing.
"""

from __future__ import annotations

import time

import pytest
from exo_page import JOINT_LABELS, ExoPage, expected_torques_nmm

from app import Design
from app.ui.screenshot import open_app, wait_revision_above
from app.ui.server import serve
from app.ui.typed import format_number

pytestmark = pytest.mark.browser

R3, R4 = JOINT_LABELS[3], JOINT_LABELS[4]
D04, L4 = "d04 · free length, mm", "l4 · upper arm length, mm"
POSE = (0.0, -10.0, 30.0, 20.0, -40.0, -80.0)  # arm raised and swung in, elbow bent


def _url(app) -> str:
    return f"http://127.0.0.1:{app.server.get_port()}"


def _shows(exo: ExoPage, label: str, value: float, timeout_s: float = 10.0) -> None:
    """Wait until the box labelled ``label`` shows ``value`` as the app writes it and its
    slider's thumb stands at it; on a timeout, fail with what the page shows."""
    deadline = time.monotonic() + timeout_s
    while True:
        shown, thumb = exo.number_box(label).input_value(), exo.slider_value(label)
        if shown == format_number(value) and thumb == pytest.approx(value, abs=1e-9):
            return
        if time.monotonic() > deadline:
            raise AssertionError(f"{label}: box {shown!r}, slider {thumb}; expected {value}")
        exo.page.wait_for_timeout(50)


def _press(exo: ExoPage, keys: str) -> int:
    """Press ``keys`` with no text box focused; the page's revision once the state changed."""
    rev = exo.revision()
    exo.page.evaluate("() => document.activeElement && document.activeElement.blur()")
    exo.page.keyboard.press(keys)
    return wait_revision_above(exo.page, rev)


def _click(exo: ExoPage, testid: str) -> int:
    rev = exo.revision()
    exo.page.locator(f'[data-testid="{testid}"]').click()
    return wait_revision_above(exo.page, rev)


def _link(exo: ExoPage, app) -> str:
    """The design link as the page shows it (Files tab), once it is the whole address."""
    exo.tab("Files")
    exo.wait_text("design-link", f"{_url(app)}/?design=1")
    return exo.text("design-link")


def _both_show(pages: tuple[ExoPage, ExoPage], app, d04: float, r4: float) -> None:
    design = Design.paper().replace(d04=d04)
    pose = (0.0, 0.0, 0.0, 0.0, r4, 0.0)
    assert app.state.design == design and app.state.dtheta_deg == pose
    for exo in pages:
        exo.wait_torques(expected_torques_nmm(design, pose))


def test_undo_and_redo_with_buttons_and_keys_across_two_pages(browser, proto):
    first = ExoPage(open_app(browser, _url(proto), 1280, 800, scene=False))
    second = ExoPage(open_app(browser, _url(proto), 1280, 800, scene=False))
    pages = (first, second)
    try:
        assert first.page.locator('[data-testid="undo"]').inner_text().strip() == "↶ Undo"
        assert second.page.locator('[data-testid="redo"]').inner_text().strip() == "Redo ↷"
        second.tab("Pose")
        second.fill(R4, 20)  # a pose change on the second page
        _both_show(pages, proto, 50.0, 20.0)

        # Ctrl+Z in a text box is the box's own: on the first page, where nothing was typed
        # yet (Chromium's text undo is the page's: it would undo a typed box), it does nothing
        rev = first.revision()
        first.number_box(R3).focus()
        first.page.keyboard.press("Control+z")
        first.page.wait_for_timeout(1000)  # beyond the pause after which a box is read
        assert first.revision() == rev and proto.history.steps == (1, 0)

        first.tab("Springs")
        first.fill(D04, 40)  # a spring on the first page
        _both_show(pages, proto, 40.0, 20.0)
        assert proto.history.steps == (2, 0)

        _click(second, "undo")  # the second page's button undoes the first's change
        _both_show(pages, proto, 50.0, 20.0)
        _shows(first, D04, 50.0)

        _press(first, "Control+z")  # the first page's keys undo the second's pose change
        _both_show(pages, proto, 50.0, 0.0)
        _shows(second, R4, 0.0)
        assert proto.history.steps == (0, 2)

        _press(second, "Control+Shift+z")  # redo, on the second page's keys
        _both_show(pages, proto, 50.0, 20.0)
        _shows(second, R4, 20.0)
        _click(first, "redo")  # and on the first page's button
        _both_show(pages, proto, 40.0, 20.0)
        _shows(first, D04, 40.0)
        assert proto.history.steps == (2, 0)
    finally:
        first.page.close()
        second.page.close()


def test_the_link_opens_the_same_design_and_pose_on_a_fresh_server(browser, proto):
    exo = ExoPage(open_app(browser, _url(proto), 1280, 800, scene=False))
    _server, fresh = serve(Design.paper(), host="127.0.0.1", port=0, block=False)
    opened = None
    try:
        exo.tab("Springs")
        exo.fill(D04, 40)
        exo.tab("Body")
        exo.fill(L4, 330)
        exo.set_joints(POSE)
        design, pose = proto.state.design, proto.state.dtheta_deg
        assert design != Design.paper() and pose == POSE
        link = _link(exo, proto)
        exo.page.context.grant_permissions(
            ["clipboard-read", "clipboard-write"], origin=_url(proto)
        )
        exo.page.locator('[data-testid="copy-link"]').click()
        exo.wait_text("copy-link", "Copied")
        assert exo.page.evaluate("() => navigator.clipboard.readText()") == link

        there = link.replace(_url(proto), _url(fresh))
        opened = ExoPage(open_app(browser, there, 1280, 800, scene=False))
        opened.wait_text("link-note", "Opened the link's design")
        assert fresh.state.design == design and fresh.state.dtheta_deg == pose
        assert fresh.state.design.l4 == 330.0 and fresh.state.design.d04 == 40.0
        # an independent evaluate; the page also receives the robot rebuilt for the new l4
        opened.wait_torques(expected_torques_nmm(design, pose), timeout_s=30)
        opened.tab("Body")
        _shows(opened, L4, 330.0)
        assert fresh.history.steps == (1, 0)  # opening the link was one step
        _press(opened, "Control+z")
        assert fresh.state.design == Design.paper() and fresh.state.dtheta_deg == (0.0,) * 6
        _shows(opened, L4, 307.0)
        assert proto.state.design == design  # the first server kept its own
    finally:
        exo.page.close()
        if opened is not None:
            opened.page.close()
        fresh.close()


@pytest.mark.parametrize(
    ("tamper", "note"),
    [
        (lambda t: t[:12] + ("B" if t[12] == "A" else "A") + t[13:], "check digits do not match"),
        (lambda t: t[: len(t) // 2], "This link was not opened"),  # cut short
        (lambda t: "1not*base64", "base64url"),
    ],
    ids=["changed", "cut", "malformed"],
)
def test_a_tampered_or_malformed_link_leaves_a_note_and_changes_nothing(
    browser, proto, tamper, note
):
    exo = ExoPage(open_app(browser, _url(proto), 1280, 800, scene=False))
    other = None
    try:
        exo.tab("Springs")
        exo.fill(D04, 40)
        link = _link(exo, proto)
        base, token = link.split("?design=")
        kept, steps = proto.state, proto.history.steps
        other = ExoPage(open_app(browser, f"{base}?design={tamper(token)}", scene=False))
        shown = other.wait_text("link-note", note)
        assert "This link was not opened" in shown and "Nothing was changed" in shown, shown
        other.page.wait_for_timeout(300)
        assert proto.state is kept and proto.history.steps == steps
        other.wait_torques(expected_torques_nmm(kept.design, kept.dtheta_deg), timeout_s=30)
        assert exo.text("link-note") == ""  # the note is the page's that opened the link
    finally:
        exo.page.close()
        if other is not None:
            other.page.close()


def test_the_report_button_downloads_the_one_page_report_of_the_design_shown(browser, proto):
    """Issue 28's `report` testid: the Files tab's report button, found by it, downloads the
    HTML report of the design and pose in use; its torque table holds the model's figures at
    R4 (an independent evaluate, rounded as the report rounds them)."""
    import re

    exo = ExoPage(open_app(browser, _url(proto), 1280, 800, scene=False))
    try:
        exo.set_joints(POSE)
        assert proto.state.dtheta_deg == POSE
        exo.tab("Files")
        button = exo.page.locator('[data-testid="report"]')
        button.wait_for(state="visible", timeout=10_000)
        with exo.page.expect_download(timeout=60_000) as got:
            button.click()
        with open(got.value.path(), encoding="utf-8") as f:
            text = f.read()
        assert "<html" in text.lower()
        want = expected_torques_nmm(proto.state.design, POSE)
        cells = re.sub(r"<[^>]+>", " ", text)
        row = re.search(r"R4\s+shoulder, flexion\s+(.*?)R5", cells, re.S).group(1)
        for kind in ("holding", "spring", "balanced"):  # N*mm, to 0.1 as the report prints
            assert f"{want[f'{kind}-R4']:.1f}" in row, (kind, want, row)
    finally:
        exo.page.close()
