"""The access key of a server that others can join (``app.ui.access``): its host rule, a new
key, its check, and the constant-time comparison. No viser here: the command line reads it
before the app starts."""

from __future__ import annotations

import hmac
import re
import secrets

from app.core.errors import InputError

KEY_LABEL = "Access key"  # the label of a page's (hidden) key box
LOOPBACK = ("127.0.0.1", "localhost", "::1")
KEY_BYTES = 24  # secrets.token_urlsafe(24): 32 characters, 192 random bits
KEY_MIN_CHARS = 16
KEY_PATTERN = re.compile(r"[A-Za-z0-9_-]+")  # what an address carries unescaped


def needs_key(host: str) -> bool:
    """Whether a server bound to ``host`` needs an access key: any host but loopback."""
    return host.strip().strip("[]").lower() not in LOOPBACK


def new_key() -> str:
    """A fresh access key (URL-safe, 32 characters)."""
    return secrets.token_urlsafe(KEY_BYTES)


def checked_key(key: str) -> str:
    """``key`` if it may be an access key (at least KEY_MIN_CHARS of A-Z a-z 0-9 _ -: it
    travels in an address unescaped), else an InputError naming it."""
    if len(key) < KEY_MIN_CHARS or KEY_PATTERN.fullmatch(key) is None:
        raise InputError(
            "--key", key, f"at least {KEY_MIN_CHARS} characters of A-Z, a-z, 0-9, _ and -"
        )
    return key


def key_matches(expected: str, given: str) -> bool:
    """Whether ``given`` is the key ``expected``, compared in constant time."""
    return hmac.compare_digest(expected.encode("utf-8"), given.encode("utf-8"))


def presenter_url(base: str, key: str) -> str:
    return f"{base}/?key={key}"
