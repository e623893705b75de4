"""Values in error messages, bounded: ``brief(value)`` is a repr of at most ``limit`` characters built
without expanding the value (a YAML alias bomb or a huge nested list costs nothing to describe).
Standard library only."""
from __future__ import annotations

import reprlib

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxtuple, _REPR.maxlist, _REPR.maxdict, _REPR.maxset = 3, 6, 6, 6, 6
_REPR.maxstring, _REPR.maxother, _REPR.maxlong = 80, 80, 40


def brief(value, limit: int = 60) -> str:
    """A repr of ``value`` of at most ``limit`` characters (an ellipsis marks the cut)."""
    text = _REPR.repr(value)
    return text if len(text) <= limit else text[: max(limit - 3, 1)] + "..."
