"""A design and a pose as a short text for a link (``?design=TOKEN``), and back.

The token holds only the design keys that differ from the paper's design (file units: mm, kg,
N/mm, degrees, as a design file writes them) and the pose (six joint increments, degrees),
as compact JSON, compressed (zlib) and written in base64url with no padding, after a version
letter. A digest (BLAKE2b, 8 bytes) of the compressed bytes rides in front of them: a link
changed or cut short on the way is refused, not read as another design. It is a check against
accidents and hand edits, not a signature (anyone can make a valid link). Reading a token
checks the design exactly as an uploaded design file is checked (``Design.from_dict``, the
part numbers looked up in the catalogue given) and the pose against the design's joint
ranges (Table 2); every refusal is a ``LinkError`` that says what is wrong.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import json
import math
import zlib
from collections.abc import Sequence
from typing import Any
from urllib.parse import parse_qs, urlsplit

from app.core.errors import DesignError, InputError
from app.design.design import Design
from app.springs.catalogue import SpringCatalogue

VERSION = "1"  # the token's first letter: the layout below
PARAM = "design"  # the link's query parameter
DIGEST_BYTES = 8
MAX_JSON_BYTES = 64 * 1024  # a token never needs more; a bigger one is refused unread
_PERSON = b"exoproto-link"


class LinkError(InputError):
    """A design link that cannot be read: malformed, tampered with, or holding a design or a
    pose that is refused (the message says which)."""

    def __init__(self, value: str, expected: str):
        shown = value if len(value) <= 40 else value[:37] + "..."
        super().__init__("link", shown, expected)


def encode(design: Design, dtheta_deg: Sequence[float] = (0.0,) * 6) -> str:
    """The token of ``design`` at pose ``dtheta_deg`` (6 increments, degrees)."""
    pose = [float(v) for v in dtheta_deg]
    if len(pose) != 6 or not all(math.isfinite(v) for v in pose):
        raise InputError("pose", list(dtheta_deg), "6 finite joint increments, degrees")
    paper = Design.paper().to_dict()
    diff = {k: v for k, v in design.to_dict().items() if v != paper[k]}
    doc: dict[str, Any] = {"d": diff}
    if any(pose):
        doc["p"] = pose
    raw = json.dumps(doc, separators=(",", ":"), sort_keys=True).encode()
    packed = zlib.compress(raw, 9)
    body = _digest(packed) + packed
    return VERSION + base64.urlsafe_b64encode(body).rstrip(b"=").decode("ascii")


def link(base_url: str, design: Design, dtheta_deg: Sequence[float] = (0.0,) * 6) -> str:
    """``base_url`` (the app's address) with the design and pose as its query."""
    return f"{base_url.split('?')[0]}?{PARAM}={encode(design, dtheta_deg)}"


def token_of(text: str) -> str:
    """The token in ``text``: a whole link (its ``design`` parameter) or the token alone."""
    text = text.strip()
    if "?" in text or "://" in text:
        found = parse_qs(urlsplit(text).query).get(PARAM)
        if not found:
            raise LinkError(text, f"a link with ?{PARAM}=... in it")
        return found[0].strip()
    return text


def decode(text: str, catalogue: SpringCatalogue | None = None) -> tuple[Design, tuple[float, ...]]:
    """(design, pose in degrees) from a token or a whole link; part numbers from
    ``catalogue`` (None: the shipped one). Raises ``LinkError`` and nothing else."""
    token = token_of(text)
    if not token:
        raise LinkError(text, "a design link (the text after ?design=)")
    if token[0] != VERSION:
        raise LinkError(token, f"a link of version {VERSION} (this one starts with {token[0]!r})")
    try:
        body = base64.urlsafe_b64decode(token[1:] + "=" * (-len(token[1:]) % 4))
    except (binascii.Error, ValueError):
        body = b""
    if not body or base64.urlsafe_b64encode(body).rstrip(b"=").decode("ascii") != token[1:]:
        # (the decoder skips foreign characters and spare bits: a token must be exactly the
        # writing of its bytes)
        raise LinkError(token, "base64url text (letters, digits, - and _ only)")
    digest, packed = body[:DIGEST_BYTES], body[DIGEST_BYTES:]
    if len(body) <= DIGEST_BYTES or digest != _digest(packed):
        raise LinkError(
            token,
            "a link as ExoProto wrote it: its check digits do not match its contents "
            "(it was changed or cut short)",
        )
    doc = _unpack(token, packed)
    try:
        design = Design.from_dict(doc.get("d"), catalogue=catalogue)  # type: ignore[arg-type]
    except DesignError as exc:
        raise LinkError(token, f"a valid design: {exc}") from None
    return design, _pose(token, doc.get("p", [0.0] * 6), design)


def _digest(data: bytes) -> bytes:
    return hashlib.blake2b(data, digest_size=DIGEST_BYTES, person=_PERSON).digest()


def _unpack(token: str, packed: bytes) -> dict[str, Any]:
    """The JSON document of a token whose digest matched (a link made elsewhere with a valid
    digest may still hold anything)."""
    inflate = zlib.decompressobj()
    try:
        raw = inflate.decompress(packed, MAX_JSON_BYTES)
    except zlib.error:
        raise LinkError(token, "compressed design data (zlib)") from None
    if inflate.unconsumed_tail:
        raise LinkError(token, f"at most {MAX_JSON_BYTES} bytes of design data")
    try:
        doc = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise LinkError(token, "design data in JSON") from None
    shape_ok = isinstance(doc, dict) and set(doc) <= {"d", "p"} and isinstance(doc.get("d"), dict)
    if not shape_ok:
        raise LinkError(token, 'a JSON object {"d": design keys, "p": pose}')
    return doc


def _pose(token: str, pose: Any, design: Design) -> tuple[float, ...]:
    """The pose of a link, checked: 6 finite numbers within the design's joint ranges."""
    ok = (
        isinstance(pose, list)
        and len(pose) == 6
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in pose)
    )
    if not ok or not all(math.isfinite(v) for v in pose):
        raise LinkError(token, f"a pose of 6 finite joint increments, degrees (got {pose!r})")
    for i, v in enumerate(pose):
        lo, hi = design.dtheta_min_deg[i], design.dtheta_max_deg[i]
        if not lo <= v <= hi:
            raise LinkError(token, f"R{i} = {v:g}° within its range [{lo:g}, {hi:g}]° (Table 2)")
    return tuple(float(v) for v in pose)
