"""The number boxes' one parser (app/ui/typed.py): what people type, read as the number they
mean, or refused with the reason; typed-in expectations, no call of the parser's own helpers."""

from __future__ import annotations

import pytest

from app.ui.typed import format_number, read_number, shown_equals


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("40", 40.0),
        (" 40 ", 40.0),
        ("\t12.5\n", 12.5),
        ("1e2", 100.0),
        ("1E2", 100.0),
        ("2.5e-3", 0.0025),
        ("1e+2", 100.0),
        ("12,5", 12.5),  # a decimal comma
        ("-12,5", -12.5),
        ("\u22125", -5.0),  # the Unicode minus
        ("\u20135", -5.0),  # an en dash typed as a minus
        ("\uff0d5", -5.0),  # the full-width hyphen-minus
        ("+7", 7.0),
        (".5", 0.5),
        ("5.", 5.0),
        ("-0", 0.0),
        ("0,25", 0.25),
        ("1,5e2", 150.0),
        ("1,0000", 1.0),  # four digits after the comma: a decimal comma, not thousands
    ],
)
def test_numbers_as_people_write_them(text, value):
    typed = read_number(text)
    assert typed.value == value and not typed.pending and typed.error is None, typed


@pytest.mark.parametrize("text", ["", "   ", "-", "\u2212", "+", ".", "1e", "1e-", "-.", "e"])
def test_the_start_of_a_number_is_pending(text):
    typed = read_number(text)
    assert typed.value is None and typed.pending and typed.error is None, typed


@pytest.mark.parametrize(
    ("text", "why"),
    [
        ("abc", "is not a number"),
        ("12a", "is not a number"),
        ("inf", "is not a number"),
        ("nan", "is not a number"),
        ("1_000", "is not a number"),
        ("0x10", "is not a number"),
        ("1.2.3", "is not a number"),
        ("--5", "is not a number"),
        ("1 000", "space inside"),
        ("1,000", "could be 1.000 or 1000"),  # thousands or decimal comma: refused, not guessed
        ("12,500", "could be 12.500 or 12500"),
        ("1,000.5", "mixes separators"),
        ("1,2,3", "mixes separators"),
    ],
)
def test_what_is_not_a_number_is_refused_with_the_reason(text, why):
    typed = read_number(text)
    assert typed.value is None and not typed.pending, typed
    assert typed.error is not None and why in typed.error and repr(text) in typed.error


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (135.08, "135.08"),
        (100.0, "100"),
        (0.0, "0"),
        (-0.0, "0"),
        (-12.5, "-12.5"),
        (4.4722823175072115, "4.47228"),
        (0.005, "0.005"),
        (1e-7, "1e-07"),
    ],
)
def test_a_box_shows_six_significant_digits(value, text):
    assert format_number(value) == text
    assert shown_equals(text, value)


def test_what_a_box_shows_reads_back_as_the_value_to_its_digits():
    for value in (135.08, -75.0, 0.015, 1234.5678, 4.4722823175072115):
        back = read_number(format_number(value)).value
        assert back == pytest.approx(value, rel=5e-6), value  # 6 significant digits
    assert not shown_equals("135.1", 135.08)
