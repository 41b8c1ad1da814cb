"""The design object: paper defaults, every refusal of issue 2 item 2, and file round trips.

Each refusal test checks that the DesignError names the key, the value received and the valid
range (the ``expected`` part), both as attributes and in the message a user reads.
"""

from __future__ import annotations

import dataclasses
import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app import Design, DesignError

ANGLE_KEYS = ("theta0_deg", "dtheta_min_deg", "dtheta_max_deg")


def refused(data: dict) -> DesignError:
    with pytest.raises(DesignError) as info:
        Design.from_dict(data)
    return info.value


def assert_names(err: DesignError, key: str, value_text: str, *range_words: str) -> None:
    """The message names the key, the value as received, and each word of the valid range."""
    msg = str(err)
    assert err.key == key
    assert msg.startswith(f"{key} = "), msg
    assert value_text in msg, msg
    for word in range_words:
        assert word in msg, f"{word!r} not in {msg!r}"


# ---- defaults ------------------------------------------------------------------------------------
def test_paper_defaults_are_tables_1_2_and_sect_4_3():
    # Typed from the paper: Table 1, Table 2 and the spring installation of Sect. 4.3.
    d = Design.paper()
    table1 = dict(l1=121, r1=125, r2=75, r3=95, l4=307, l5=225, m1=2.1, m2=1.2)
    for key, value in table1.items():
        assert getattr(d, key) == value, key
    assert d.a4 == pytest.approx(0.44 * 307, rel=1e-15)
    assert d.a5 == pytest.approx(0.425 * 225, rel=1e-15)
    assert d.theta0_deg == (0, -38, 0, 0, 106, 90)
    assert d.dtheta_min_deg == (-15, -40, -60, -70, -75, -140)
    assert d.dtheta_max_deg == (20, 10, 60, 80, 75, 0)
    springs = dict(b1=0.5 * 121, b4=0.44 * 307, b5=0.425 * 225, c1=30, c4=30, c5=30)
    springs |= dict(d01=20, d04=50, d05=35)
    for key, value in springs.items():
        assert getattr(d, key) == pytest.approx(value, rel=1e-15), key
    assert (d.k1, d.k4, d.k5) == (None, None, None)


def test_design_is_immutable_and_replace_validates():
    d = Design.paper()
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.l1 = 100.0  # type: ignore[misc]
    assert d.replace(l1=130).l1 == 130.0
    assert d.l1 == 121.0
    with pytest.raises(DesignError) as info:
        d.replace(l4=-1.0)
    assert_names(info.value, "l4", "-1.0", "200 <= value <= 450 mm")
    with pytest.raises(DesignError) as info:
        d.replace(l7=1.0)
    assert_names(info.value, "l7", "1.0", "known key", "'l1'")


# ---- refusals ------------------------------------------------------------------------------------
def test_unknown_key_is_refused_naming_the_known_keys():
    err = refused({"l1": 120, "arm_length": 300})
    assert_names(err, "arm_length", "300", "a known key", "'l4'", "'theta0_deg'")


@pytest.mark.parametrize(
    ("key", "value", "value_text", "words"),
    [
        ("l1", "121", "'121'", ("a number", "mm")),
        ("m1", True, "True", ("a number", "kg")),
        ("m2", None, "None", ("a number", "kg")),
        ("a4_frac", [0.4], "[0.4]", ("a number",)),
        ("k4", "5", "'5'", ("a number", "N/mm")),
        ("theta0_deg", [0, -38, 0, 0, 106], "[0, -38, 0, 0, 106]", ("a list of 6",)),
        ("dtheta_max_deg", [1] * 7, "[1, 1, 1, 1, 1, 1, 1]", ("a list of 6",)),
        ("dtheta_min_deg", -15, "-15", ("a list of 6",)),
        ("theta0_deg", "0,0,0,0,0,0", "'0,0,0,0,0,0'", ("a list of 6",)),
    ],
)
def test_wrong_types_are_refused(key, value, value_text, words):
    assert_names(refused({key: value}), key, value_text, *words)


def test_wrong_type_inside_an_angle_list_names_the_element():
    err = refused({"theta0_deg": [0, -38, "x", 0, 106, 90]})
    assert_names(err, "theta0_deg[2]", "'x'", "a number", "deg")
    err = refused({"dtheta_max_deg": [20, 10, 60, False, 75, 0]})
    assert_names(err, "dtheta_max_deg[3]", "False", "a number")


@pytest.mark.parametrize(
    ("json_value", "value_text"), [("NaN", "nan"), ("Infinity", "inf"), ("-Infinity", "-inf")]
)
@pytest.mark.parametrize(
    ("key", "words"),
    [
        ("l4", ("finite", "200 <= value <= 450 mm")),
        ("m2", ("finite", "0.3 <= value <= 4 kg")),
        ("a5_frac", ("finite", "0.3 <= value <= 0.8")),
        ("d04", ("finite", "0 <= value <= 400 mm")),
        ("k1", ("finite", "0 < value <= 100 N/mm")),
    ],
)
def test_non_finite_json_values_are_refused_with_the_range(json_value, value_text, key, words):
    # Python's json module parses the non-standard NaN/Infinity literals into floats, so they
    # reach validation and must be refused there.
    with pytest.raises(DesignError) as info:
        Design.from_json(f'{{"{key}": {json_value}}}')
    assert_names(info.value, key, f"= {value_text} ", *words)


def test_non_finite_angle_is_refused():
    with pytest.raises(DesignError) as info:
        Design.from_json('{"theta0_deg": [0, -38, 0, NaN, 106, 90]}')
    assert_names(info.value, "theta0_deg[3]", "nan", "finite", "degrees")
    with pytest.raises(DesignError) as info:
        Design.from_json('{"dtheta_max_deg": [20, 10, 60, 80, 1e999, 0]}')  # 1e999 parses as inf
    assert_names(info.value, "dtheta_max_deg[4]", "inf", "finite")


# The plausible ranges, typed in from the table of app/design/fields.py's FIELDS (mm, kg, fraction).
RANGES = {
    "l1": (40, 250, "mm"), "r1": (40, 250, "mm"), "r2": (20, 200, "mm"), "r3": (30, 250, "mm"),
    "l4": (200, 450, "mm"), "l5": (150, 350, "mm"), "m1": (0.5, 6, "kg"), "m2": (0.3, 4, "kg"),
    "a4_frac": (0.3, 0.8, "-"), "a5_frac": (0.3, 0.8, "-"),
    "b1": (5, 250, "mm"), "c1": (5, 150, "mm"), "b4": (5, 450, "mm"), "c4": (5, 150, "mm"),
    "b5": (5, 350, "mm"), "c5": (5, 150, "mm"),
    "d01": (0, 400, "mm"), "d04": (0, 400, "mm"), "d05": (0, 400, "mm"),
}  # fmt: skip


@pytest.mark.parametrize("key", sorted(RANGES))
def test_values_outside_the_plausible_range_are_refused_with_the_range(key):
    lo, hi, unit = RANGES[key]
    for value in (lo - 1e-6 * max(1.0, abs(lo)) if lo else -1e-9, hi * (1 + 1e-9), -250.0, 1e9):
        err = refused({key: value})
        assert_names(err, key, f"= {float(value)!r} ", f"{lo:g} <= value <= {hi:g} {unit}")
        assert "(" in str(err)  # the reason for the range is given


def test_the_issue_examples_are_refused():
    # typed in from issue 14: each accepted silently before
    assert_names(refused({"l4": 1e9}), "l4", "1000000000.0", "450 mm")
    assert_names(refused({"m2": 50}), "m2", "50.0", "4 kg")
    # a spring attached past the end of its link (plausible l4, b4 beyond it)
    assert_names(refused({"l4": 250, "b4": 260}), "b4", "260.0", "b4 <= l4 = 250 mm")
    assert_names(refused({"l1": 50}), "b1", "60.5", "b1 <= l1 = 50 mm")
    assert_names(refused({"l5": 150, "b5": 151}), "b5", "151.0", "b5 <= l5 = 150 mm")
    # a joint limit of 200 deg at R5: more than the elbow can do
    lo = [-15, -40, -60, -70, -75, -200]
    err = refused({"dtheta_min_deg": lo})
    assert_names(err, "dtheta_min_deg[5]", "-200.0", "<= 150 deg at R5", "dtheta_max_deg[5] = 0")


def test_bounds_themselves_are_accepted():
    d = Design.from_dict({"l4": 200, "m1": 6, "m2": 0.3, "a4_frac": 0.8, "c4": 150, "l5": 350})
    assert (d.l4, d.m1, d.m2, d.c4) == (200.0, 6.0, 0.3, 150.0)
    d = Design.from_dict({"l1": 40, "b1": 20, "a5_frac": 0.3, "b4": 5, "d04": 0, "k4": 100})
    assert (d.l1, d.b1, d.b4, d.k4) == (40.0, 20.0, 5.0, 100.0)
    assert Design.from_dict({"b4": 307}).b4 == 307.0  # at the end of the link


@pytest.mark.parametrize("i", range(6))
def test_min_equal_to_max_and_spans_beyond_the_joint_are_refused(i):
    span = (60, 70, 180, 180, 180, 150)[i]  # typed in from app/design/fields.py's JOINT_SPAN_DEG
    lo, hi = [-1.0] * 6, [1.0] * 6
    lo[i], hi[i] = 0.0, 0.0
    err = refused({"dtheta_min_deg": lo, "dtheta_max_deg": hi})
    assert_names(err, f"dtheta_min_deg[{i}]", "0.0", f"< dtheta_max_deg[{i}] = 0")
    lo[i], hi[i] = -span / 2, span / 2  # exactly the span: accepted
    assert Design.from_dict({"dtheta_min_deg": lo, "dtheta_max_deg": hi}).dtheta_max_deg[i] == (
        span / 2
    )
    hi[i] = span / 2 + 1.0
    err = refused({"dtheta_min_deg": lo, "dtheta_max_deg": hi})
    assert_names(err, f"dtheta_max_deg[{i}]", repr(span / 2 + 1.0), f"<= {span} deg at R{i}")


def test_initial_angles_beyond_one_turn_are_refused():
    err = refused({"theta0_deg": [0, -38, 0, 0, 106, 190]})
    assert_names(err, "theta0_deg[5]", "190", "-180 <= value <= 180 deg")


@pytest.mark.parametrize(
    ("n", "b", "c"),
    [("1", 60.5, 30.0), ("4", 0.44 * 307, 30.0), ("5", 0.425 * 225, 30.0)],
)
def test_free_length_at_or_beyond_sqrt_b2_c2_is_refused(n, b, c):
    limit = math.hypot(b, c)  # Eq. 8: 1 - d0 / sqrt(b^2 + c^2) must stay positive
    for d0 in (limit, limit + 5.0):
        err = refused({"d0" + n: d0})
        assert_names(err, "d0" + n, repr(d0), f"sqrt(b{n}^2 + c{n}^2) = {limit:.3f} mm")
    err = refused({"d0" + n: -1.0})
    assert_names(err, "d0" + n, "-1.0", "0 <= value <= 400 mm")
    # just below the limit is a valid (very stiff) NZFL spring, and d0 = 0 is the ZFL case
    assert getattr(Design.from_dict({"d0" + n: limit * (1 - 1e-9)}), "d0" + n) < limit
    assert getattr(Design.from_dict({"d0" + n: 0}), "d0" + n) == 0.0


def test_the_limit_follows_the_installation_given_in_the_same_file():
    # with b4 = 40, c4 = 30 the limit is 50 mm: d04 = 50 (the paper's) is now refused
    err = refused({"b4": 40, "c4": 30})
    assert_names(err, "d04", "50.0", "sqrt(b4^2 + c4^2) = 50.000 mm")


@pytest.mark.parametrize("i", range(6))
def test_min_above_max_is_refused(i):
    # min > max can only happen with min > 0 or max < 0, i.e. with the initial pose outside the
    # permitted range; both are refused, naming the element and the bound it must respect.
    lo, hi = list(Design.paper().dtheta_min_deg), list(Design.paper().dtheta_max_deg)
    lo[i], hi[i] = 5.0, 3.0
    err = refused({"dtheta_min_deg": lo, "dtheta_max_deg": hi})
    assert_names(err, f"dtheta_min_deg[{i}]", "5.0", "<= 0 deg", f"R{i}")
    lo[i], hi[i] = -3.0, -5.0
    err = refused({"dtheta_min_deg": lo, "dtheta_max_deg": hi})
    assert_names(err, f"dtheta_max_deg[{i}]", "-5.0", ">= 0 deg", f"R{i}")


def test_stiffness_override_outside_its_range_is_refused():
    for value in (0, -3.5, 100.5):
        err = refused({"k5": value})
        assert_names(err, "k5", repr(float(value)), "0 < value <= 100 N/mm", "null")


def test_spring_that_can_collapse_is_refused():
    # b5 = c5 and th5 = 0 inside R5's range (th5 in [-50, 90] deg): the spring shrinks to zero
    # length at dth5 = -90 deg and its torque is 0/0 there.
    assert_names(refused({"b5": 30.0}), "b5", "30.0", "different from c5 = 30.0 mm")
    # R1 aligns at th1 = -90 deg: reachable once dth1 may go to -52 deg
    lo = [-15, -60, -60, -70, -75, -140]
    err = refused({"b1": 30.0, "dtheta_min_deg": lo})
    assert_names(err, "b1", "30.0", "different from c1 = 30.0 mm")
    # R4 aligns at th4 = 0: reachable with th4,0 = 60 deg and dth4 down to -75 deg
    err = refused({"b4": 30.0, "d04": 20.0, "theta0_deg": [0, -38, 0, 0, 60, 90]})
    assert_names(err, "b4", "30.0", "different from c4 = 30.0 mm")


def test_equal_spring_arms_are_accepted_where_they_never_align():
    # b1 = c1 is harmless while th1 stays in the paper's [-78, -28] deg, away from -90 deg
    d = Design.from_dict({"b1": 30.0})
    assert d.b1 == d.c1 == 30.0


def test_top_level_json_must_be_an_object():
    with pytest.raises(DesignError) as info:
        Design.from_json("[1, 2, 3]")
    assert info.value.key == "<design>"
    assert "list" in str(info.value)
    assert "JSON object" in str(info.value)


# ---- files ---------------------------------------------------------------------------------------
def test_partial_file_takes_paper_values(tmp_path):
    path = tmp_path / "partial.json"
    path.write_text('{"l4": 320, "k4": 4.5, "theta0_deg": [0, -30, 0, 0, 100, 90]}')
    d = Design.load(path)
    assert (d.l4, d.k4, d.theta0_deg) == (320.0, 4.5, (0, -30, 0, 0, 100, 90))
    paper = Design.paper()
    for key in paper.to_dict():
        if key not in ("l4", "k4", "theta0_deg"):
            assert getattr(d, key) == getattr(paper, key), key
    assert Design.load(_write(tmp_path, "{}")) == paper


def _write(tmp_path, text: str):
    path = tmp_path / "d.json"
    path.write_text(text)
    return path


def test_save_load_round_trip_is_exact(tmp_path):
    d = Design.paper().replace(
        l1=118.37,
        m2=1.234567891234,
        a5_frac=0.41,
        d05=0.0,
        k1=None,
        k4=3.25,
        k5=1e-3,
        theta0_deg=[1.5, -37.0, 0.25, -2.0, 105.0, 88.0],
    )
    path = tmp_path / "design.json"
    d.save(path)
    back = Design.load(path)
    assert back == d
    assert json.loads(path.read_text())["k1"] is None  # null in the file, as documented
    assert Design.from_json(d.to_json()) == d


@settings(max_examples=40, deadline=None)
@given(
    st.dictionaries(
        st.sampled_from(("r1", "r2", "r3", "l4", "l5", "m1", "m2")),
        st.floats(min_value=0.5, max_value=200, allow_nan=False),
    ),
    st.floats(min_value=0.3, max_value=0.8),
)
def test_any_valid_partial_design_round_trips(tmp_path_factory, changes, frac):
    lo_hi = {k: RANGES[k][:2] for k in changes}
    clamped = {k: min(max(v, lo_hi[k][0]), lo_hi[k][1]) for k, v in changes.items()}
    d = Design.from_dict({**clamped, "a4_frac": frac})
    path = tmp_path_factory.mktemp("rt") / "d.json"
    d.save(path)
    assert Design.load(path) == d


def test_malformed_json_file_is_refused(tmp_path):
    path = _write(tmp_path, '{"l1": 121,, "l4": 307}')
    with pytest.raises(DesignError) as info:
        Design.load(path)
    assert info.value.key == "<file>"
    assert "valid JSON" in str(info.value)
    assert "line 1" in str(info.value)


def test_missing_file_is_refused(tmp_path):
    path = tmp_path / "nowhere" / "design.json"
    with pytest.raises(DesignError) as info:
        Design.load(path)
    assert info.value.key == "<file>"
    assert str(path) in str(info.value)
    assert "readable design file" in str(info.value)


def test_numpy_scalars_are_numbers_and_a_bom_is_tolerated(tmp_path):
    import numpy as np

    d = Design.paper().replace(l4=np.float32(300.5), m1=np.int64(2))
    assert d.l4 == 300.5 and d.m1 == 2.0 and isinstance(d.l4, float)
    f = tmp_path / "bom.json"
    f.write_bytes(b"\xef\xbb\xbf" + b'{"l5": 230}')
    assert Design.load(f).l5 == 230.0


def test_save_into_a_missing_folder_names_the_folder_and_writes_nothing(tmp_path):
    from app.core.errors import InputError

    target = tmp_path / "no_such_folder" / "d.json"
    with pytest.raises(InputError, match=r"no_such_folder.*is not one") as info:
        Design.paper().save(target)
    assert info.value.field == "path"
    assert not target.parent.exists()
    Design.paper().save(tmp_path / "d.json")  # an existing folder: written, and reads back
    assert Design.load(tmp_path / "d.json") == Design.paper()


def test_old_import_paths_still_reach_the_one_statement_of_each_name():
    """The field table moved to app.design.fields, g and the joints to app.core and
    MOTOR_JOINTS to app.core.joints: the old paths re-export the same objects."""
    from app.core import joints, units
    from app.design import actuators, fields
    from app.design.design import (
        DESCRIPTIONS,
        FIELDS,
        JOINTS,
        SPRING_JOINTS,
        STIFFNESS_RANGE,
        UNITS,
        G,
        Range,
    )

    assert FIELDS is fields.FIELDS and UNITS is fields.UNITS and Range is fields.Range
    assert DESCRIPTIONS is fields.DESCRIPTIONS and STIFFNESS_RANGE is fields.STIFFNESS_RANGE
    assert (JOINTS, SPRING_JOINTS) == (joints.JOINTS, joints.SPRING_JOINTS)
    assert actuators.MOTOR_JOINTS is joints.MOTOR_JOINTS
    assert G == units.G == 9.81
