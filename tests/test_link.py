"""The design link's codec (app/io/link.py): random valid designs and poses come back exactly;
a token changed anywhere, cut short, or holding a design the file reader refuses is refused with
a LinkError that says why. Forged tokens are built here from the layout the module documents
(version letter, base64url of an 8-byte BLAKE2b digest and the zlib'd JSON), not by its code."""

from __future__ import annotations

import base64
import hashlib
import json
import zlib

import numpy as np
import pytest

from app import Design
from app.core.errors import DesignError
from app.design.fields import FIELDS
from app.io.link import LinkError, decode, encode, link, token_of
from app.springs.catalogue import default_catalogue

FLOAT_KEYS = [  # the numeric keys with a range, the angle lists left out
    k
    for k, (_u, _d, r) in FIELDS.items()
    if r is not None and isinstance(getattr(Design.paper(), k, None), float)
]


def _forge(doc: object, raw: bytes | None = None, digest_ok: bool = True) -> str:
    """A token of ``doc`` (or of ``raw`` bytes as the compressed part), digest right or wrong."""
    packed = raw if raw is not None else zlib.compress(json.dumps(doc).encode())
    digest = hashlib.blake2b(packed, digest_size=8, person=b"exoproto-link").digest()
    if not digest_ok:
        digest = bytes([digest[0] ^ 1]) + digest[1:]
    return "1" + base64.urlsafe_b64encode(digest + packed).rstrip(b"=").decode()


def _random_designs(n_valid: int, seed: int = 0) -> list[Design]:
    """Designs with 1-8 keys drawn within their ranges (sometimes a catalogue part), those the
    design's validation accepts."""
    rng = np.random.default_rng(seed)
    parts = list(default_catalogue().parts)
    paper = Design.paper()
    out: list[Design] = []
    for _ in range(20 * n_valid):
        keys = rng.choice(FLOAT_KEYS, size=rng.integers(1, 9), replace=False)
        changes: dict[str, object] = {}
        for k in keys:
            r = FIELDS[str(k)][2]
            assert r is not None
            changes[str(k)] = float(np.round(rng.uniform(r.lo, r.hi), int(rng.integers(0, 6))))
        if rng.random() < 0.3:
            j = str(rng.choice(["1", "4", "5"]))
            changes.pop(f"d0{j}", None)
            changes[f"part{j}"] = str(rng.choice(parts))
            changes[f"cable{j}"] = float(np.round(rng.uniform(0, 40), 1))
        try:
            out.append(paper.replace(**changes))
        except DesignError:
            continue
        if len(out) == n_valid:
            break
    return out


def _random_pose(rng: np.random.Generator, design: Design) -> tuple[float, ...]:
    lo, hi = np.asarray(design.dtheta_min_deg), np.asarray(design.dtheta_max_deg)
    return tuple(float(v) for v in rng.uniform(lo, hi))


def test_random_valid_designs_and_poses_come_back_exactly():
    designs = _random_designs(150)
    assert len(designs) == 150
    assert sum(any(d.spring_part(j)[0] for j in ("R1", "R4", "R5")) for d in designs) >= 5
    rng = np.random.default_rng(1)
    for d in designs:
        pose = _random_pose(rng, d)
        back, back_pose = decode(encode(d, pose))
        assert back == d and back.to_dict() == d.to_dict()
        assert back_pose == pose


def test_the_paper_at_rest_is_a_short_token_and_a_change_of_a_few_keys_stays_short():
    paper = Design.paper()
    token = encode(paper)
    assert len(token) < 40, token
    assert decode(token) == (paper, (0.0,) * 6)
    d = paper.replace(d04=40.0, l4=350.0, b4=140.2, payload_kg=1.5)
    token = encode(d, (1.0, -15.0, -5.0, 15.0, -45.0, -100.0))
    assert len(token) < 160, (len(token), token)


def test_a_whole_link_or_the_token_alone_is_read():
    d = Design.paper().replace(c4=40.0)
    url = link("http://10.0.0.5:8080/?fixedDpr=1", d, (0, 0, 0, 0, 10, -20))
    assert url.startswith("http://10.0.0.5:8080/?design=1")
    assert token_of(url) == encode(d, (0, 0, 0, 0, 10, -20))
    assert decode(url) == (d, (0.0, 0.0, 0.0, 0.0, 10.0, -20.0))
    assert decode(f"  {token_of(url)}\n")[0] == d


def test_every_single_character_changed_or_cut_is_refused():
    d = Design.paper().replace(d04=40.0, l4=350.0)
    token = encode(d, (1.0, -15.0, -5.0, 15.0, -45.0, -100.0))
    alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_"
    for i in range(1, len(token)):
        for c in (alphabet[(alphabet.index(token[i]) + 1) % 64], "+", "%"):
            with pytest.raises(LinkError):
                decode(token[:i] + c + token[i + 1 :])
    for n in range(1, len(token)):
        with pytest.raises(LinkError):
            decode(token[:n])
    with pytest.raises(LinkError):
        decode(token + "A")


def test_a_tampered_token_is_said_to_be_changed():
    good = _forge({"d": {"d04": 40.0}})
    assert decode(good)[0] == Design.paper().replace(d04=40.0)  # the layout is the documented one
    with pytest.raises(LinkError, match="check digits do not match"):
        decode(_forge({"d": {"d04": 40.0}}, digest_ok=False))


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("", "a design link"),
        ("2abcdef", "a link of version 1"),
        ("1$$$$", "base64url"),
        ("http://127.0.0.1:8080/?demo=1", "?design="),
        (_forge(None, raw=b"not zlib at all"), "compressed design data"),
        (_forge(None, raw=zlib.compress(b"\xff\xfe")), "design data in JSON"),
        (_forge([1, 2]), 'a JSON object {"d"'),
        (_forge({"d": {}, "x": 1}), 'a JSON object {"d"'),
        (_forge({"d": {}, "p": [0, 0, 0, 0, 0]}), "a pose of 6 finite"),
        (_forge({"d": {}, "p": [0, 0, 0, 0, 0, "a"]}), "a pose of 6 finite"),
        (_forge({"d": {}, "p": [0, 0, 0, 0, 90, 0]}), "R4 = 90° within its range [-75, 75]°"),
        (_forge(None, raw=zlib.compress(b" " * 70_000 + b"{}")), "at most 65536 bytes"),
    ],
)
def test_malformed_links_are_refused_with_the_reason(text, words):
    with pytest.raises(LinkError) as exc:
        decode(text)
    assert words in str(exc.value), str(exc.value)
    assert str(exc.value).startswith("link = ")


@pytest.mark.parametrize(
    "keys",
    [{"d04": -5.0}, {"l4": 1000.0}, {"b4": 12.0}, {"wings": 2}, {"part4": "NO-SUCH-PART"}],
)
def test_a_design_refused_as_a_file_is_refused_as_a_link_with_the_same_words(keys):
    """The same validation as an uploaded design file (Design.from_json, the Files tab)."""
    with pytest.raises(DesignError) as as_file:
        Design.from_json(json.dumps(keys))
    with pytest.raises(LinkError) as as_link:
        decode(_forge({"d": keys}))
    assert str(as_file.value) in str(as_link.value)
