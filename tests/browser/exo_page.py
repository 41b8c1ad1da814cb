"""Drive the prototype's page the way a user does, and read its readouts back as numbers.

Controls are found by their visible label; a slider is moved by filling the number box beside it
(that fires the server's ``on_update``, see shared/notes/browser-tests.md). Every wait is on
something the app writes (the status element's ``data-revision``, a readout's text), never a
fixed sleep.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from playwright.sync_api import Locator, Page
from playwright.sync_api import TimeoutError as PlaywrightTimeout

from app import Design, evaluate
from app.ui.screenshot import revision, show_tab, wait_revision_above

JOINTS = ("R0", "R1", "R2", "R3", "R4", "R5")
SPRING_JOINTS = ("R1", "R4", "R5")
# The torque table shows whole N*mm: a cell agrees with the model to its rounding.
NMM_TOL = 0.5 + 1e-6

JOINT_LABELS = (
    "Δθ0 R0 · shoulder girdle, forward / back, °",
    "Δθ1 R1 · shoulder girdle, up / down, °",
    "Δθ2 R2 · shoulder, abduction, °",
    "Δθ3 R3 · shoulder, horizontal swing, °",
    "Δθ4 R4 · shoulder, flexion, °",
    "Δθ5 R5 · elbow, forearm lift, °",
)

# Reads every torque cell at once: {testid: text}.
_CELLS_JS = """
() => Object.fromEntries([...document.querySelectorAll(
    '[data-testid^="holding-"], [data-testid^="spring-"], [data-testid^="balanced-"],'
    + '[data-testid^="k-"], [data-testid^="d-"]')].map(e => [e.dataset.testid, e.textContent]))
"""

# True when every expected N*mm cell is within tol of its expected value.
_CELLS_MATCH_JS = """
([expected, tol]) => Object.entries(expected).every(([id, v]) => {
  const e = document.querySelector(`[data-testid="${id}"]`);
  if (!e) return false;
  const x = parseFloat(e.textContent);
  return Number.isFinite(x) && Math.abs(x - v) <= tol;
})
"""


def expected_torques_nmm(design: Design, dtheta_deg: Sequence[float]) -> dict[str, float]:
    """The torque cells the page should show, from an independent call of ``evaluate``."""
    ev = evaluate(design, np.radians(np.asarray(dtheta_deg, dtype=float)))
    out = {}
    for i, j in enumerate(JOINTS):
        out[f"holding-{j}"] = float(ev.holding[0, i] * 1e3)
        out[f"balanced-{j}"] = float(ev.balanced[0, i] * 1e3)
    for n, j in enumerate(SPRING_JOINTS):
        out[f"spring-{j}"] = float(ev.spring[0, n] * 1e3)
    return out


def expected_springs(design: Design, dtheta_deg: Sequence[float]) -> dict[str, str]:
    """Stiffness and length cells as the page formats them (3 and 1 decimals)."""
    ev = evaluate(design, np.radians(np.asarray(dtheta_deg, dtype=float)))
    out = {}
    for n, j in enumerate(SPRING_JOINTS):
        out[f"k-{j}"] = f"{ev.stiffness[n] / 1e3:.3f} N/mm"
        out[f"d-{j}"] = f"{ev.spring_length[0, n] * 1e3:.1f} mm"
    return out


def _row(label: str) -> str:
    """XPath of the panel row of the control labelled exactly ``label``."""
    assert '"' not in label, label  # XPath 1.0 string literals cannot escape quotes
    return (
        f'//label[normalize-space(.)="{label}"]'
        "/ancestor::div[contains(@class,'mantine-Flex-root')][1]/parent::div"
    )


class ExoPage:
    """One browser page on the prototype."""

    def __init__(self, page: Page):
        self.page = page

    # ---- navigation and input ---------------------------------------------------------------
    def tab(self, name: str) -> None:
        show_tab(self.page, name)

    def number_box(self, label: str) -> Locator:
        """The box where the number of the control labelled exactly ``label`` is typed: the
        typed box laid over a slider (a text box with an empty label in the row before the
        slider's, app/ui/number_field.py), or the control's own box (a typed box without a slider,
        or the number box of a viser slider that has no typed box, such as the movement's time)."""
        row = _row(label)
        return self.page.locator(
            f"xpath={row}/preceding-sibling::div[1][.//label[not(normalize-space())]]"
            "//input[contains(@class,'TextInput-input')]"
            f" | {row}[not(preceding-sibling::div[1][.//label[not(normalize-space())]])]"
            "//input[contains(@class,'TextInput-input') or contains(@class,'NumberInput-input')]"
        )

    def slider_value(self, label: str) -> float:
        """Where the thumb of the slider labelled exactly ``label`` stands (its aria-valuenow)."""
        thumb = self.page.locator(
            f"xpath={_row(label)}//div[contains(@class,'mantine-Slider-thumb')]"
        )
        return float(thumb.get_attribute("aria-valuenow") or "nan")

    def fill(self, label: str, value: float, timeout_s: float = 10.0) -> int:
        """Type ``value`` into the control's number box; wait for the new state; its revision."""
        box = self.number_box(label)
        text = f"{value:g}"
        rev = self.revision()
        if box.input_value() == text:
            return rev  # no change to wait for
        box.fill(text)
        return wait_revision_above(self.page, rev, timeout_s)

    def set_joints(self, dtheta_deg: Sequence[float]) -> None:
        """Fill the six joint boxes (Pose tab) with increments, degrees: R5 first, then R4 to
        R0, so that the elbow is bent before the shoulder turns (the sliders keep to the
        wearer's range of motion: R4 well below 0 with R5 at 0 straightens the elbow past
        straight, and would be stopped at the limit)."""
        self.tab("Pose")
        pairs = list(zip(JOINT_LABELS, dtheta_deg, strict=True))
        for label, v in reversed(pairs):
            self.fill(label, v)

    def wait_number_at_least(self, label: str, minimum: float, timeout_s: float = 30.0) -> None:
        """Wait until the number box labelled ``label`` shows a value >= ``minimum``."""
        self.page.wait_for_function(
            """([label, minimum]) => {
              const l = [...document.querySelectorAll('label')]
                .find(e => e.textContent.trim() === label);
              const box = l && l.closest('.mantine-Flex-root')
                .querySelector('input.mantine-NumberInput-input');
              return !!box && parseFloat(box.value) >= minimum;
            }""",
            arg=[label, minimum],
            timeout=timeout_s * 1e3,
            polling=50,
        )

    def revision(self) -> int:
        return revision(self.page)

    # ---- readouts ---------------------------------------------------------------------------
    def text(self, testid: str) -> str:
        return self.page.locator(f'[data-testid="{testid}"]').first.inner_text().strip()

    def cells(self) -> dict[str, str]:
        return self.page.evaluate(_CELLS_JS)

    def torques_nmm(self) -> dict[str, float]:
        """Every numeric torque cell, N*mm (the '–' of joints without a spring is left out)."""
        out = {}
        for k, v in self.cells().items():
            if k.startswith(("holding-", "spring-", "balanced-")) and v.strip() not in ("–", ""):
                out[k] = float(v)
        return out

    def wait_torques(self, expected: dict[str, float], timeout_s: float = 10.0) -> None:
        """Wait until the torque cells equal ``expected`` to the display's rounding; on a
        timeout, fail with the cells that differ."""
        try:
            self.page.wait_for_function(
                _CELLS_MATCH_JS, arg=[expected, NMM_TOL], timeout=timeout_s * 1e3, polling=50
            )
        except PlaywrightTimeout as exc:
            shown = self.torques_nmm()
            diff = {
                k: (shown.get(k), round(v, 2))
                for k, v in expected.items()
                if k not in shown or abs(shown[k] - v) > NMM_TOL
            }
            raise AssertionError(
                f"readouts differ from evaluate (shown, expected): {diff}"
            ) from exc

    def wait_text(self, testid: str, contains: str, timeout_s: float = 10.0) -> str:
        self.page.wait_for_function(
            "([id, s]) => (document.querySelector(`[data-testid=\"${id}\"]`)?.textContent ?? '')"
            ".includes(s)",
            arg=[testid, contains],
            timeout=timeout_s * 1e3,
        )
        return self.text(testid)

    def panel_text(self) -> str:
        return self.page.locator("body").inner_text()
