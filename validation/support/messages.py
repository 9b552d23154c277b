"""A value as a one-line message repeats it: cut where it is too long to read."""

from __future__ import annotations

import math
from typing import Any

#: Longest value a message repeats, characters of its repr; a longer one is cut (``shown``).
SHOWN_CHARACTERS = 80


def shown(value: Any) -> str:
    """``repr(value)`` for a one-line message: cut to about ``SHOWN_CHARACTERS`` with its length
    said, and an integer too long to read given by its number of digits."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 3 * SHOWN_CHARACTERS:
        # from the bits: Python refuses to print an integer of more than 4300 digits
        return f"<an integer of {math.floor(value.bit_length() * math.log10(2)) + 1} digits>"
    text = repr(value)
    if len(text) <= SHOWN_CHARACTERS:
        return text
    return f"{text[: SHOWN_CHARACTERS - 20]}... <{len(text)} characters>"
