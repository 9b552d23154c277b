"""Public names removed without notice, kept for one release with a FutureWarning (as the old scene keys are)."""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable


def renamed(old: str, new: Callable, commit: str) -> Callable:
    """``new`` under its former public name ``old`` (renamed in ``commit``): each call warns
    with a FutureWarning naming the function to use instead, then returns ``new``'s result."""
    replacement = f"{new.__module__}.{new.__qualname__}"

    @functools.wraps(new)
    def former(*args, **kwargs):
        warnings.warn(f"{old} is deprecated (renamed in {commit}) and will be removed in the next release: use "
                      f"{replacement}, which takes the same arguments", FutureWarning, stacklevel=2)
        return new(*args, **kwargs)

    former.__name__ = former.__qualname__ = old.rsplit(".", 1)[-1]
    former.__doc__ = f"Deprecated former name of ``{replacement}`` (with a FutureWarning)."
    return former
