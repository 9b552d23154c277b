"""Process trees from /proc (Linux): signal a command once it is busy, and check it leaves no worker."""

from __future__ import annotations

import subprocess
import time
from collections.abc import Callable
from pathlib import Path


def _children() -> dict[int, list[int]]:
    tree: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                parent = int((entry / "stat").read_text().rpartition(")")[2].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            tree.setdefault(parent, []).append(int(entry.name))
    return tree


def descendants(pid: int) -> set[int]:
    """Every process below ``pid``."""
    tree, out, todo = _children(), set(), [pid]
    while todo:
        for child in tree.get(todo.pop(), []):
            out.add(child)
            todo.append(child)
    return out


def alive(pid: int) -> bool:
    """True if ``pid`` runs (a zombie does not)."""
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rpartition(")")[2].split()[0] != "Z"
    except OSError:
        return False


#: Seconds an interrupted command and its workers have to end before the test calls it a hang.
ENDS_WITHIN = 30.0


def interrupt_when_busy(process: subprocess.Popen, sig: int, busy: Callable[[], bool]) -> str:
    """Wait (at most 120 s) until ``busy()`` and the command has worker processes, send
    ``sig``, and check that the command ends and leaves no worker alive; its stderr. "Ends"
    means within ``ENDS_WITHIN`` s, a bound on a hang, not on speed (a loaded machine once
    took over 2 s). The process is killed if anything fails."""
    try:
        deadline = time.monotonic() + 120
        while not busy() and time.monotonic() < deadline and process.poll() is None:
            time.sleep(0.05)
        workers = descendants(process.pid)
        assert busy() and process.poll() is None and workers
        process.send_signal(sig)
        start = time.monotonic()
        _, stderr = process.communicate(timeout=ENDS_WITHIN)
        while any(alive(pid) for pid in workers) and time.monotonic() - start < ENDS_WITHIN:
            time.sleep(0.05)
        assert not [pid for pid in workers if alive(pid)]
        return stderr or ""
    finally:
        if process.poll() is None:
            process.kill()
