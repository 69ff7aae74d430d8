"""Configured secrets (API keys) kept out of everything a run prints or writes.

A backend registers each key it reads; `redact` replaces every registered key in text, so
an endpoint that echoes the request's Authorization header into its reply cannot put the key
into the summary, --json, a recording, a report or a rerun log.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable
from typing import Any

MASK = "[REDACTED]"
MIN_SECRET = 4  # shorter values would mask ordinary words; no real key is that short

_lock = threading.Lock()
_secrets: set[str] = set()


def register_secret(secret: str | None) -> None:
    """Keep `secret` out of every later output of this process."""
    if secret and len(secret) >= MIN_SECRET:
        with _lock:
            _secrets.add(secret)


def registered_secrets() -> tuple[str, ...]:
    with _lock:
        return tuple(sorted(_secrets, key=len, reverse=True))  # longest first: no partial masks


def redact(text: str, extra: Iterable[str] = ()) -> str:
    """`text` with every registered (and `extra`) secret replaced by MASK."""
    for secret in (*registered_secrets(), *(s for s in extra if len(s) >= MIN_SECRET)):
        if secret in text:
            text = text.replace(secret, MASK)
    return text


def redact_value(value: Any) -> Any:
    """A JSON-like value (dicts, lists, strings) with every registered secret masked."""
    if not registered_secrets():
        return value
    if isinstance(value, str):
        return redact(value)
    if isinstance(value, dict):
        return {key: redact_value(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [redact_value(item) for item in value]
    return value
