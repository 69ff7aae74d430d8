"""Text from users and models made safe to print: no escape sequences, no control bytes.

An instruction or a model reply can carry ANSI escapes that recolour, move the cursor or
retitle the user's terminal; the summary and error lines print them as nothing instead.
"""

from __future__ import annotations

import re

# CSI and OSC sequences first (so their parameters go too), then any other C0/C1 control.
_ESCAPES = re.compile(r"\x1b\[[0-?]*[ -/]*[@-~]|\x1b\][^\x07\x1b]*(?:\x07|\x1b\\)?|\x1b.?")
_CONTROLS = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")


def printable(text: str) -> str:
    """`text` without escape sequences and control characters (newlines and tabs kept)."""
    return _CONTROLS.sub("", _ESCAPES.sub("", text))
