"""The A/B comparison (app/ui/panels/compare.py): is B better than A at the shown pose?

The headline is the change in size, |B| - |A|: a motor torque going from +187 to -197 N·mm grew
by 5% (and changed direction), it did not fall by 384. Every difference is that of the numbers
as displayed (187 -> 91 reads -96, 6% -> 7% reads +1 pt), and the design keys that changed are
written with their unit and precision (None as what it stands for: "synthesised")."""

from __future__ import annotations

import html
import math
import re

from app.design.actuators import MOTOR_JOINTS
from app.design.design import JOINTS
from app.design.fields import DESCRIPTIONS, PART_KEYS, UNITS
from app.ui.colours import A_HEX
from app.ui.readouts.common import STYLE, num

MINUS = "\u2212"  # the words' minus sign (the cells keep "-", which the tests read as numbers)
# decimals a design key is written with, by its unit (the panels' steps: 0.5 mm, 0.01 kg, ...)
DECIMALS = {"mm": 1, "kg": 2, "N/mm": 3, "-": 3, "deg": 1, "N": 0}
BETTER_HEX, WORSE_HEX = "#2f9e44", "#e03131"


def shown(value: float, decimals: int = 0) -> float:
    """``value`` as the readout displays it, rounded to ``decimals`` (the number a reader sees;
    -0 is 0)."""
    return float(f"{value:.{decimals}f}") + 0.0


def signed(value: float, decimals: int = 0) -> str:
    """A signed number with the typographic minus: "+10", "−96", "0"."""
    if value == 0:
        return "0"
    return f"{value:+.{decimals}f}".replace("-", MINUS)


def size_change(a: float, b: float) -> tuple[float, float | None, bool]:
    """(|B| - |A|, that change in % of |A| or None when A shows 0, whether the direction
    reversed) of two torques as displayed (whole N·mm)."""
    sa, sb = shown(a), shown(b)
    change = abs(sb) - abs(sa)
    pct = None if sa == 0 else 100.0 * change / abs(sa)
    return change, pct, sa * sb < 0


def size_change_words(label: str, a: float, b: float, unit: str = "N·mm") -> str:
    """One torque from A to B in words, its size first: "R4 motor: +187 → −197 N·mm, 5% larger,
    direction reversed" (whole N·mm and whole % of the displayed numbers)."""
    change, pct, flipped = size_change(a, b)
    sa, sb = shown(a), shown(b)
    if change == 0:
        size = "the same size"
    elif pct is None:
        size = f"{signed(change)} {unit} from 0"
    else:
        word = "larger" if change > 0 else "smaller"
        size = f"{abs(pct):.0f}% {word}" if round(abs(pct)) >= 1 else f"under 1% {word}"
    reversed_ = ", direction reversed" if flipped else ""
    return f"{label}: {signed(sa)} → {signed(sb)} {unit}, {size}{reversed_}"


def points_change(a_pct: float, b_pct: float) -> str:
    """B - A of two whole percentages as displayed, in points: 6% -> 7% is "+1 pt"."""
    d = shown(b_pct) - shown(a_pct)
    return f"{signed(d)} pt"


def design_value_text(key: str, value, with_unit: bool = True) -> str:
    """A design key's value with its unit and precision: "276.3 mm", "4.472 N/mm"; None as what
    it stands for ("synthesised" for a stiffness, "idealised" for a part, "l1 / 2" for a link's
    centre of mass); lists element by element."""
    if value is None:
        if key in PART_KEYS:
            return "idealised (no part)"
        found = re.search(r"\(null: ([^,)]+)", DESCRIPTIONS.get(key, ""))
        return found.group(1) if found else "none"
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, str):
        return value
    unit = UNITS.get(key, "")
    places = DECIMALS.get(unit, 3)
    after = "" if unit in ("", "-") or not with_unit else f" {unit}"
    if isinstance(value, (list, tuple)):
        inner = ", ".join(f"{float(v):.{places}f}".replace("-", MINUS) for v in value)
        return f"[{inner}]{after}"
    if not math.isfinite(float(value)):
        return str(value)
    return f"{float(value):.{places}f}".replace("-", MINUS) + after


def changed_words(changed: dict) -> str:
    """'Changed from A': each key A → B with its unit, or 'none (B = A)'."""
    items = []
    for k, v in changed.items():
        numbers = all(isinstance(x, (int, float)) and not isinstance(x, bool)
                      for x in (v["A"], v["B"]))  # fmt: skip
        a = design_value_text(k, v["A"], with_unit=not numbers)  # "50.0 → 40.0 mm"
        items.append(f"{k} {a} → {design_value_text(k, v['B'])}")
    return ", ".join(items) or "none (B = A)"


def headline_html(c: dict) -> str:
    """The motors' torques at this pose from A to B, each in words, size first; green where
    B's is smaller, red where larger."""
    p = c["at_pose"]
    lines = []
    for j in MOTOR_JOINTS:
        a, b = p["A"]["balanced_nmm"][j], p["B"]["balanced_nmm"][j]
        change = size_change(a, b)[0]
        colour = BETTER_HEX if change < 0 else WORSE_HEX if change > 0 else "inherit"
        lines.append(
            f'<div data-testid="ab-words-{j}" data-change="{change:g}" style="color:{colour}">'
            f"{html.escape(size_change_words(f'{j} motor', a, b))}</div>"
        )
    return (
        '<div data-testid="ab-headline" style="font-size:0.8em;margin-bottom:4px">'
        "<b>Is B better?</b> The motor torque each motor must give at this pose, A → B (smaller "
        f"is better):{''.join(lines)}</div>"
    )


def ab_table(c: dict | None) -> str:
    """A, B and the change in size |B| − |A| at the current pose: holding and motor torque per
    joint (N·mm), motor use (%) and the springs' share of the weight (points), every difference
    from the displayed numbers. ``c`` from ``app.studies.compare.compare``."""
    if c is None:
        return (
            '<div data-testid="ab" class="exo-note" style="font-size:0.8em">No design kept as A '
            "yet.</div>"
        )
    p = c["at_pose"]
    rows = []
    for q, word in (("holding_nmm", "Holding"), ("balanced_nmm", "Motor")):
        same = all(shown(p["A"][q][j]) == shown(p["B"][q][j]) for j in JOINTS)
        if q == "holding_nmm" and same:
            rows.append(  # same masses and lengths: one line instead of six equal rows
                '<tr><td class="l" colspan="4" data-testid="ab-holding-same">Holding torques: '
                "the same for A and B (same body and lengths); see the main table.</td></tr>"
            )
            continue
        for j in JOINTS:
            a, b = p["A"][q][j], p["B"][q][j]
            change, _, flipped = size_change(a, b)
            kind = q.split("_")[0]
            turn = ' <span title="direction reversed">⇄</span>' if flipped else ""
            rows.append(
                f'<tr><td class="l">{word} <b>{j}</b></td>'
                f'<td data-testid="ab-A-{kind}-{j}">{num(a)}</td>'
                f'<td data-testid="ab-B-{kind}-{j}">{num(b)}</td>'
                f'<td data-testid="ab-size-{kind}-{j}">{num(change)}{turn}</td></tr>'
            )
    for j in MOTOR_JOINTS:
        a, b = p["A"]["motor_use_pct"][j], p["B"]["motor_use_pct"][j]
        rows.append(
            f'<tr><td class="l">Use of motor <b>{j}</b></td><td data-testid="ab-A-use-{j}">'
            f'{a:.0f}%</td><td data-testid="ab-B-use-{j}">{b:.0f}%</td>'
            f'<td data-testid="ab-diff-use-{j}">{points_change(a, b)}</td></tr>'
        )
    a, b = p["A"]["spring_share_pct"], p["B"]["spring_share_pct"]
    rows.append(
        '<tr><td class="l">Weight carried by springs</td>'
        f'<td data-testid="ab-A-share">{a:.0f}%</td><td data-testid="ab-B-share">{b:.0f}%</td>'
        f'<td data-testid="ab-diff-share">{points_change(a, b)}</td></tr>'
    )
    return (
        f"{STYLE}{headline_html(c)}"
        '<table class="exo-t" data-testid="ab"><tr><th class="l">At this pose, N·mm'
        f'</th><th style="color:{A_HEX}">A</th><th>B (live)</th><th>|B| − |A|</th></tr>'
        f"{''.join(rows)}</table>"
        '<p class="exo-note">|B| − |A|: the change in size of the numbers shown (⇄: the torque '
        "changed direction); use and share in points.</p>"
        f'<p class="exo-note" data-testid="ab-changed">Changed from A: '
        f"{html.escape(changed_words(c['changed_keys']))}.</p>"
    )
