"""A number as typed into a box, read on the server: the one parser of every number box.

Why a text box and not viser's number box: viser 1.1.1's number box (Mantine's NumberInput,
on react-number-format) filters keystrokes and pastes in the page, and the server only ever
sees what is left. Measured in headless Chromium (2026-12, tests/browser/test_browser_typed.py
keeps the cases): "1e2" typed or pasted arrives as 12, a Unicode minus is dropped ("−5" arrives
as 5, the sign lost), an emptied box sends nothing and stays blank while the old value is used,
and on leaving the box it clamps an out-of-range entry to the slider's end and sends that (d04 =
999 refused, then 200 taken). A text box sends the text as typed, so that the server can read
what the user meant, or refuse it with a note, and then put the value in use back.

Pure: no viser here.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

# Characters read as a minus sign: the Unicode minus (what word processors and many web pages
# write), the en dash, the small and the full-width hyphen-minus.
MINUS_SIGNS = "\u2212\u2013\ufe63\uff0d"
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
_START = re.compile(r"[+-]?\d*\.?\d*([eE][+-]?)?")  # what a number can begin with
_THOUSANDS = re.compile(r"[+-]?\d{1,3},\d{3}([eE][+-]?\d+)?")  # "1,000": 1 or 1000?


@dataclass(frozen=True)
class Typed:
    """What a box's text says.

    value: the number meant, or None. pending: no number yet, but the text may still become
    one (empty, "-", "1e", "."): the user may be typing. error: why the text is not a number
    (None when it is one, or pending)."""

    value: float | None
    pending: bool = False
    error: str | None = None


def read_number(text: str) -> Typed:
    """The number meant by ``text``, as people write it: spaces around it, a Unicode minus,
    a decimal comma ("12,5" is 12.5), an exponent ("1e2" is 100).

    Refused, with the reason: letters and other signs, a comma and a point together, a comma
    before exactly three digits ("1,000" reads as 1 or as 1000), spaces inside, "inf", "nan".
    """
    s = text.strip()
    for m in MINUS_SIGNS:
        s = s.replace(m, "-")
    if any(c.isspace() for c in s):
        return Typed(None, error=f"{text!r} has a space inside the number")
    if "," in s:
        if "." in s or s.count(",") > 1:
            return Typed(None, error=f"{text!r} mixes separators: write one decimal point")
        if _THOUSANDS.fullmatch(s):
            one, other = s.replace(",", "."), s.replace(",", "")
            why = f"{text!r} could be {one} or {other}: write it without the comma, or with a point"
            return Typed(None, error=why)
        s = s.replace(",", ".")
    if _NUMBER.fullmatch(s):
        return Typed(float(s))
    if _START.fullmatch(s):
        return Typed(None, pending=True)
    return Typed(None, error=f"{text!r} is not a number")


def format_number(value: float) -> str:
    """A value as a box shows it: up to 6 significant digits, no trailing zeros, no "-0"."""
    text = f"{value:.6g}"
    return "0" if text == "-0" else text


def shown_equals(text: str, value: float) -> bool:
    """True when a box showing ``text`` shows ``value`` (to the box's 6 significant digits)."""
    return text == format_number(value)
