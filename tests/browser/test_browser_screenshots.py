"""Reference screenshots of five key views (issue 5 item 2), compared with a noise tolerance.

Each view is reached the way a user gets there (number boxes, tabs, a checkbox) on a fresh
server, at a fixed 1280x800 viewport with the app's fixed initial camera, once the page has
settled (two identical frames, the software-WebGL notice closed). See ``snapshots.py`` for the
tolerance and for refreshing the references (``EXOPROTO_UPDATE_SNAPSHOTS=1``).
"""

from __future__ import annotations

import pytest
from exo_page import JOINT_LABELS, ExoPage
from snapshots import check

from app.ui.screenshot import settled_screenshot

pytestmark = pytest.mark.browser

DRAGGED_POSE = (0.0, -10.0, 30.0, 20.0, -40.0, -80.0)  # arm raised and swung in, elbow bent
MOV3_TIME_S = 2.5  # mid-play; scrubbed, not played, so the frame is always the same


def view_initial(exo: ExoPage) -> None:
    """What a visitor sees first."""


def view_dragged_workspace(exo: ExoPage) -> None:
    exo.set_joints(DRAGGED_POSE)
    exo.tab("Workspace")
    exo.page.get_by_label("Show workspace (Fig. 9)", exact=True).check()
    # the legend is written after the point cloud was sent
    exo.page.wait_for_selector('[data-testid="ws-legend"]', state="attached", timeout=30_000)


def view_relief_map(exo: ExoPage) -> None:
    """The cloud coloured by shoulder relief, once its map's job is done (the same sample and
    colours every run: app.studies.relief_map)."""
    exo.tab("Workspace")
    exo.page.get_by_label("Show workspace (Fig. 9)", exact=True).check()
    exo.page.get_by_label("Colour by", exact=True).click()
    exo.page.get_by_role("option", name="Shoulder relief, device worn", exact=True).click()
    # the legend is written once the map's dots were sent
    exo.page.wait_for_selector(
        '[data-testid="relief-legend"][data-state="ready"]', state="attached", timeout=120_000
    )


def view_mov3_mid(exo: ExoPage) -> None:
    exo.tab("Movements")
    exo.fill("Time, s", MOV3_TIME_S)
    exo.page.get_by_text("Time, s", exact=True).first.evaluate(
        "e => e.scrollIntoView({block: 'start'})"
    )


def view_spring_error(exo: ExoPage) -> None:
    exo.tab("Springs")
    exo.fill("d01 · free length, mm", 150)
    exo.wait_text("springs-error-R1", "d01")
    exo.page.locator('[data-testid="springs-error-R1"]').scroll_into_view_if_needed()


VIEWS = {
    "initial": view_initial,
    "dragged-workspace": view_dragged_workspace,
    "relief-map": view_relief_map,
    "mov3-mid": view_mov3_mid,
    "spring-error": view_spring_error,
}


@pytest.mark.parametrize("name", list(VIEWS))
def test_screenshot_matches_reference(scene_exo, name):
    VIEWS[name](scene_exo)
    check(name, settled_screenshot(scene_exo.page))


def test_joint_labels_are_the_apps():
    """The views drive the joints by these labels; a renamed slider must fail loudly here."""
    from app.ui.server import JOINT_LABELS as APP_LABELS

    app_labels = tuple(
        f"Δθ{i} {APP_LABELS[j]}, °" for i, j in enumerate(("R0", "R1", "R2", "R3", "R4", "R5"))
    )
    assert app_labels == JOINT_LABELS
