"""A one-line progress bar on the terminal for long runs (one step per scene and model).

Drawn on stderr, and only when both stdout and stderr are terminals and the environment
is not CI (``CI`` set to anything but ``""``, ``0`` or ``false``); callers disable it for
``--json``. A background thread redraws the elapsed time of the current step twice a
second, so a model that runs for minutes still shows life. When disabled every method
does nothing.
"""

from __future__ import annotations

import os
import shutil
import sys
import threading
import time
from typing import TextIO


def on_terminal() -> bool:
    """True if a progress bar may be drawn: stdout and stderr are TTYs and not in CI."""
    ci = os.environ.get("CI", "").strip().lower()
    if ci not in ("", "0", "false", "no"):
        return False
    return _isatty(sys.stdout) and _isatty(sys.stderr)


def _isatty(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


class Progress:
    """Progress over ``total`` steps, drawn on ``stream`` if ``enabled``.

    Use ``start(label)`` when a step begins, ``advance()`` when it ends, ``grow(count)`` when
    a study finds it has more steps than it first counted, ``write(text)`` to print a line to
    stdout without garbling the bar, ``close()`` at the end.
    """

    _WIDTH = 24  # bar cells

    def __init__(self, total: int, *, enabled: bool, stream: TextIO | None = None) -> None:
        self.total = max(total, 0)
        self.enabled = enabled
        self.stream = stream if stream is not None else sys.stderr
        self._done = 0
        self._label = ""
        self._since = time.monotonic()
        self._begin = self._since
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        if enabled:
            self._thread = threading.Thread(target=self._tick, daemon=True)
            self._thread.start()

    def start(self, label: str) -> None:
        with self._lock:
            self._label, self._since = label, time.monotonic()
        self._draw()

    def grow(self, count: int) -> None:
        with self._lock:
            self.total += max(count, 0)
        self._draw()

    def advance(self) -> None:
        with self._lock:
            self._done = min(self._done + 1, self.total)
        self._draw()

    def write(self, text: str) -> None:
        """Print ``text`` on stdout above the bar."""
        with self._lock:
            self._clear()
            print(text, flush=True)
        self._draw()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        with self._lock:
            self._clear()

    def _tick(self) -> None:
        while not self._stop.wait(0.5):
            self._draw()

    def _clear(self) -> None:
        if self.enabled:
            self.stream.write("\r\033[K")
            self.stream.flush()

    def _draw(self) -> None:
        if not self.enabled or self._stop.is_set():
            return
        with self._lock:
            now = time.monotonic()
            filled = round(self._WIDTH * self._done / self.total) if self.total else 0
            bar = "#" * filled + "-" * (self._WIDTH - filled)
            line = (
                f"[{bar}] {self._done}/{self.total}  {self._label}  {now - self._since:5.1f} s"
                f"  (total {now - self._begin:.0f} s)"
            )
            columns = shutil.get_terminal_size((80, 20)).columns
            self.stream.write("\r\033[K" + line[: max(columns - 1, 10)])
            self.stream.flush()
