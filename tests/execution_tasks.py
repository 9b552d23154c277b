"""Tasks for the execution tests: module-level (worker processes import them by name) and light."""

from __future__ import annotations

import os
import signal


def square(x: int) -> int:
    return x * x


def die_every_time(log: str) -> None:
    """Note the attempt in ``log``, then kill this worker process (as the OOM killer would)."""
    with open(log, "a") as handle:
        handle.write(f"{os.getpid()}\n")
    os.kill(os.getpid(), signal.SIGKILL)


def call(job: tuple) -> object:
    """``function(argument)`` for a (function, argument) pair: several kinds of task in one call."""
    function, argument = job
    return function(argument)


def process_id(_: object) -> int:
    return os.getpid()


def after(seconds: float, marker: str | None = None) -> float:
    """``seconds``, returned after sleeping that long (a task that finishes at a known time),
    writing the file ``marker`` (if given) just before."""
    import time

    time.sleep(seconds)
    if marker is not None:
        with open(marker, "w"):
            pass
    return seconds


def after_marking(job: tuple[float, str]) -> float:
    """``after(seconds, marker)`` of a (seconds, marker) pair."""
    return after(*job)
