"""Running many tasks: in local worker processes or on a Dask distributed cluster, one calling convention.

``run_tasks(function, tasks, execution)`` returns ``[function(task) for task in tasks]``,
computed where ``execution`` says:

* local (default): ``workers`` processes (default one per core, at most one per task), each a
  one-process ``concurrent.futures.ProcessPoolExecutor`` (spawned, so no thread state is
  forked), so a process that dies loses exactly the task it was running. One worker runs
  the tasks in this process. A worker process dies with its parent, also on ``kill -9``
  (Linux: ``prctl(PR_SET_PDEATHSIG)``; elsewhere a watchdog thread that exits when the
  parent changes), and ignores SIGINT: the client ends its workers itself. Workers a call leaves
  idle stay warm for the next call in this process (``start_workers`` starts them ahead, so
  their imports overlap the client's own work; ``close_workers`` ends them).
* ``scheduler``: every task goes to the Dask distributed scheduler at that address
  (``distributed.Client(address)``); its workers need only the project installed.

A task lost with its worker is retried once, then returned as ``Lost`` with the reason.
Locally this module does the retry; on a Dask cluster the scheduler does, as many times as
its ``distributed.scheduler.allowed-failures`` says (1 for the retry-once rule; Dask's default
is 3; docs/cluster.md), and a task it gives up on (``KilledWorker``) or that the cluster
cancels (its scheduler gone) is ``Lost``. A cluster whose workers all died (a worker killed
with its nanny, or one without a nanny) leaves its tasks waiting for a worker that never
comes: with ``Execution.timeout`` the client waits at most that long for the next result,
then returns every task not yet finished as ``Lost`` (``timeout_for`` derives it from the
tasks' estimated cost). Any other error of a task is raised on the client at once. Results
come back to the client, which ``on_done`` hands them to in the order they finish, in batches:
a value from a worker waits up to ``HOLD_S`` for others (so that the client stores a batch at
once, not every run by itself), one computed in this process is handed on at once; whatever
ends ``run_tasks`` early (Ctrl-C, an error) ends the runs in flight: local workers are
killed, Dask futures cancelled.
"""

from __future__ import annotations

import atexit
import concurrent.futures
import contextlib
import ctypes
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, TypeVar

from validation.support.faults import EnvironmentFault
from validation.support.progress import Progress

T = TypeVar("T")
R = TypeVar("R")

#: Retries of a task whose local worker process died while running it.
RETRIES = 1
#: Seconds to wait for a Dask scheduler to answer, and for a Dask client to close.
CONNECT_TIMEOUT_S = 10.0
CLOSE_TIMEOUT_S = 1.0
#: How long the client waits for a starting worker process to report its pid before it kills it.
START_TIMEOUT_S = 1.0
#: ``timeout_for``: the client's wait for the next Dask result, as a multiple of the largest
#: task's estimated seconds (the runner may refine a run three times, each at most doubling
#: its work: 15 times the first, and the estimate is a guide, validation/pipeline/cost.py),
#: plus a floor for what the estimate leaves out (a fresh worker importing the project, the
#: transfers).
TIMEOUT_FACTOR = 50.0
TIMEOUT_FLOOR_S = 30.0
#: How often the client looks for finished Dask tasks, s.
POLL_S = 0.05
#: Longest a value from a worker waits on the client for others to be handed on with it, s: a
#: store commit costs as much as writing 50 results, and a sweep's runs finish every few ms.
HOLD_S = 0.5
_PR_SET_PDEATHSIG = 1
#: Why no local worker can start, almost always: a spawned worker imports the main module, and a
#: script that runs models at its top level runs them again there.
START_FAILURE = ("local worker processes die while starting: a script that runs models on several processes must "
                 "keep that code under `if __name__ == \"__main__\":` (each worker imports the script), or run on one "
                 "process (Execution(workers=1), --workers 1)")


@dataclass(frozen=True)
class Execution:
    """Where tasks run.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (>= 1); None: one per core. At most one per task is started.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://HOST:PORT``); every task goes
        there. Not with ``workers``: the cluster's workers are its own.
    timeout : float, optional
        On a Dask cluster, the longest the client waits for the next result, s (> 0); when
        none comes, every task not yet finished is ``Lost``. None: as long as it takes.
        Local workers need none: a process that dies is seen at once.
    """

    workers: int | None = None
    scheduler: str | None = None
    timeout: float | None = None

    def __post_init__(self) -> None:
        workers = self.workers
        if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
            raise ValueError(f"workers = {workers!r}: must be an integer >= 1 (local worker processes)")
        if self.scheduler is not None:
            if not isinstance(self.scheduler, str) or not self.scheduler.strip():
                raise ValueError(f"scheduler = {self.scheduler!r}: must be a scheduler address such as "
                                 "tcp://HOST:8786")
            if self.workers is not None:
                raise ValueError(f"workers = {self.workers!r}: give local workers or a scheduler "
                                 f"({self.scheduler!r}), not both")
            _check_address(self.scheduler)
        timeout = self.timeout
        if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float))
                                    or not 0 < timeout < math.inf):
            raise ValueError(f"timeout = {timeout!r}: must be a finite number of seconds > 0")

    def local_processes(self, tasks: int) -> int:
        """Local worker processes for ``tasks`` tasks: ``workers`` (default one per core), at most ``tasks``."""
        return max(1, min(self.workers or os.cpu_count() or 1, tasks))


def _check_address(address: str) -> None:
    """ValueError naming ``address`` unless it is a Dask address ``[SCHEME://]HOST:PORT``."""
    from distributed.comm import get_address_host_port

    try:
        get_address_host_port(address)
    except ValueError as error:
        raise ValueError(f"scheduler = {address!r}: must be a Dask scheduler address [SCHEME://]HOST:PORT such as "
                         f"tcp://HOST:8786 ({error})") from None


def timeout_for(seconds: float) -> float:
    """``Execution.timeout`` for tasks of at most ``seconds`` estimated seconds each:
    ``TIMEOUT_FACTOR`` times that plus ``TIMEOUT_FLOOR_S``, s."""
    return TIMEOUT_FACTOR * seconds + TIMEOUT_FLOOR_S


@dataclass(frozen=True)
class Lost:
    """A task lost with its worker after its retry, or with a cluster that stopped answering: why,
    for the ``failed`` status it is reported as."""

    reason: str


def run_tasks(
    function: Callable[[T], R],
    tasks: Sequence[T],
    execution: Execution | None = None,
    *,
    on_done: Callable[[list[tuple[int, R]]], None] | None = None,
    progress: Progress | None = None,
    labels: Sequence[str] | None = None,
) -> list[R | Lost]:
    """``[function(task) for task in tasks]`` where ``execution`` says (see the module docstring).

    Parameters
    ----------
    function : callable
        A module-level function (workers import it by name) of one task.
    tasks : sequence
        Its arguments; picklable.
    execution : Execution, optional
        Default: local processes, one per core.
    on_done : callable, optional
        ``on_done([(index, value), ...])``, called on the client with the tasks finished since
        its last call (not ``Lost`` ones), in the order they finished: a task run in this
        process at once, before the next starts; from workers, those that finished within
        ``HOLD_S`` of the first of them, after the workers got their next tasks; what is held
        when ``run_tasks`` is interrupted (KeyboardInterrupt, SystemExit) is handed on first.
    progress : Progress, optional
        Started with a label, advanced once per task.
    labels : sequence of str, optional
        What each task is (such as ``scene / model``), for the progress line of local
        processes: the task running in this process, or the last one finished.

    Returns
    -------
    list
        The values in task order, ``Lost`` where a task was lost with its worker twice.
    """
    execution = execution or Execution()
    tasks = list(tasks)
    values: list[Any] = [None] * len(tasks)
    if not tasks:
        return values

    local = execution.scheduler is None
    processes = execution.local_processes(len(tasks)) if local else 0
    header = f"{len(tasks)} runs on {processes} process{'es' if processes > 1 else ''}"

    def finish(batch: list[tuple[int, Any]]) -> None:
        for index, value in batch:
            values[index] = value
            if progress is not None:
                progress.advance()
                if labels is not None and processes > 1:
                    progress.start(f"{header}; finished {labels[index]}")
        done = [(index, value) for index, value in batch if not isinstance(value, Lost)]
        if on_done is not None and done:
            on_done(done)

    if not local:
        _on_dask(function, tasks, execution, finish, progress)
        return values
    if progress is not None:
        progress.start(header)
    if processes == 1:
        for index, task in enumerate(tasks):
            if progress is not None and labels is not None:
                progress.start(labels[index])
            finish([(index, function(task))])
    else:
        _on_processes(function, tasks, processes, finish)
    return values


# --- local worker processes -----------------------------------------------------------------

def _die_with_parent(parent: int) -> None:
    """Worker initializer: leave SIGINT to the client, and die when the client dies."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    else:
        threading.Thread(target=_exit_when_orphaned, args=(parent,), daemon=True).start()
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)


def _exit_when_orphaned(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(0.2)
    os._exit(1)


@dataclass(frozen=True)
class _Worker:
    """One worker process: a one-process pool, and a future of its pid (for killing it)."""

    pool: concurrent.futures.ProcessPoolExecutor
    pid: concurrent.futures.Future

    @classmethod
    def start(cls, context) -> _Worker:
        pool = concurrent.futures.ProcessPoolExecutor(1, mp_context=context, initializer=_die_with_parent,
                                                      initargs=(os.getpid(),))
        return cls(pool, pool.submit(os.getpid))

    def process_id(self) -> int | None:
        """The pid, once the process has started (None if it died first)."""
        try:
            return self.pid.result(timeout=START_TIMEOUT_S)
        except (concurrent.futures.TimeoutError, BrokenProcessPool):
            return None  # not started in time (it dies with this process), or it died first

    def died_starting(self) -> bool:
        """The process died before it ran anything (its start, such as importing the main module, failed)."""
        try:
            self.pid.result(timeout=START_TIMEOUT_S)
        except BrokenProcessPool:
            return True
        except concurrent.futures.TimeoutError:
            return False
        return False

    def kill(self) -> None:
        """End the process at once, whatever it is running, also while it is still starting."""
        # the pool's own table has the pid from the spawn on; the pid future only once the
        # imports are done, and a process left to finish them holds up the interpreter's exit
        pids = set(getattr(self.pool, "_processes", None) or ())
        if self.pid.done() and self.pid.exception() is None:
            pids.add(self.pid.result())
        for pid in pids:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        self.pool.shutdown(wait=False, cancel_futures=True)

    def alive(self) -> bool:
        """The process is starting or runs (without waiting for a start)."""
        if not self.pid.done():
            return True
        if self.pid.exception() is not None:
            return False  # it died before it ran anything
        try:
            os.kill(self.pid.result(), 0)
        except ProcessLookupError:
            return False
        return True


#: Local workers left idle by the last ``run_tasks`` (or started by ``start_workers``), kept warm
#: for the next one in this process; ended with the process (``close_workers`` at exit).
_WARM: list[_Worker] = []


def start_workers(execution: Execution | None, tasks: int) -> None:
    """Start the local workers ``run_tasks`` would use for ``tasks`` tasks now, so that their start
    (a spawn and the imports, about a second) overlaps what the client does before it sends them;
    nothing for one worker (this process) or a Dask cluster."""
    execution = execution or Execution()
    if execution.scheduler is not None:
        return
    wanted = execution.local_processes(tasks)
    if wanted > 1:
        context = multiprocessing.get_context("spawn")
        _WARM.extend(_Worker.start(context) for _ in range(wanted - len(_WARM)))


def close_workers() -> None:
    """End the warm local workers at once (they are idle, or still starting)."""
    while _WARM:
        _WARM.pop().kill()


atexit.register(close_workers)


def _on_processes(function: Callable, tasks: list, processes: int,
                  finish: Callable[[list[tuple[int, Any]]], None]) -> None:
    context = multiprocessing.get_context("spawn")
    queue = deque(range(len(tasks)))
    losses = [0] * len(tasks)
    # warm workers first (a worker that died idle is dropped: no task is charged for it)
    idle: list[_Worker] = [worker for worker in _WARM[:processes] if worker.alive()]
    for worker in _WARM[:processes]:
        if worker not in idle:
            worker.pool.shutdown(wait=False, cancel_futures=True)
    del _WARM[:processes]
    running: dict[concurrent.futures.Future, tuple[int, _Worker]] = {}
    held = _Held(finish)
    try:
        while queue or running or held.values:
            while queue and len(running) < processes:
                # started when needed (not blocking), so a lost process is replaced only if work is left
                worker = idle.pop() if idle else _Worker.start(context)
                index = queue.popleft()
                running[worker.pool.submit(function, tasks[index])] = (index, worker)
            # the values the waits brought are handed on (the client stores them) only once
            # their workers have their next tasks: a worker does not wait for the client
            held.hand_on(everything=not running)
            if not running:
                continue
            done, _ = concurrent.futures.wait(running, timeout=held.left(),
                                              return_when=concurrent.futures.FIRST_COMPLETED)
            for future in done:
                index, worker = running.pop(future)
                try:
                    value = future.result()
                except BrokenProcessPool:
                    # the process is gone (its pid may be reused): close the pool, do not kill
                    worker.pool.shutdown(wait=False, cancel_futures=True)
                    if worker.died_starting():  # every worker would: no task can run
                        raise EnvironmentFault(START_FAILURE) from None
                    losses[index] += 1
                    if losses[index] <= RETRIES:
                        queue.appendleft(index)
                    else:
                        held.add(index, Lost(f"its worker process (last pid {worker.process_id()}) died while "
                                             f"running it, {losses[index]} times (retried {RETRIES})"))
                    continue
                idle.append(worker)
                held.add(index, value)
    except BaseException as error:
        for worker in idle + [worker for _, worker in running.values()] + _WARM:
            worker.kill()
        _WARM.clear()
        held.interrupted(error)
        raise
    _WARM.extend(idle)


class _Held:
    """Values back from workers, held for ``HOLD_S`` from the first of them, then handed on
    together (``finish``)."""

    def __init__(self, finish: Callable[[list[tuple[int, Any]]], None]) -> None:
        self.values: list[tuple[int, Any]] = []
        self._finish, self._since = finish, 0.0

    def add(self, index: int, value: Any) -> None:
        if not self.values:
            self._since = time.monotonic()
        self.values.append((index, value))

    def left(self) -> float | None:
        """Seconds until the held values are due (None: nothing is held)."""
        return max(0.0, self._since + HOLD_S - time.monotonic()) if self.values else None

    def hand_on(self, everything: bool = False) -> None:
        """Hand the held values on if they are due (or ``everything``)."""
        if self.values and (everything or self.left() == 0.0):
            batch, self.values = self.values, []
            self._finish(batch)

    def interrupted(self, error: BaseException) -> None:
        """Hand on what is held when ``error`` is an interrupt (not a task's or the client's error)."""
        if not isinstance(error, Exception):
            self.hand_on(everything=True)


# --- Dask distributed ------------------------------------------------------------------------

def _on_dask(function: Callable, tasks: list, execution: Execution,
             finish: Callable[[list[tuple[int, Any]]], None], progress: Progress | None) -> None:
    from distributed import Client, KilledWorker, as_completed  # only a cluster run needs Dask

    address, timeout = execution.scheduler, execution.timeout
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError) as error:
        raise ValueError(f"scheduler = {address!r}: no Dask scheduler answers there ({error})") from None
    futures: dict = {}
    held = _Held(finish)
    try:
        if progress is not None:
            workers = len(client.scheduler_info().get("workers", {}))
            progress.start(f"{len(tasks)} runs on the Dask cluster at {address} ({workers} workers now)")
        futures = {client.submit(function, task, pure=False): index for index, task in enumerate(tasks)}
        completed = as_completed(futures)
        last = time.monotonic()  # of the last result (or the submission)
        while futures:
            held.hand_on()
            batch = completed.next_batch(block=False)
            if not batch:
                if timeout is not None and time.monotonic() - last > timeout:
                    reason = (f"no result from the Dask cluster at {address} for {timeout:.3g} s (the timeout of "
                              "these runs): its workers died or hang")
                    for index in futures.values():
                        held.add(index, Lost(reason))
                    held.hand_on(everything=True)
                    return  # the futures are cancelled below
                time.sleep(POLL_S)
                continue
            for future in batch:
                index = futures.pop(future)
                try:
                    value = future.result()  # raises the task's own error here
                except (KilledWorker, concurrent.futures.CancelledError) as error:
                    # given up on after its retries, or cancelled by the cluster (its scheduler gone)
                    value = Lost(" ".join(str(error).split()))
                held.add(index, value)
                future.release()
            last = time.monotonic()
        held.hand_on(everything=True)
    except BaseException as error:
        held.interrupted(error)
        raise
    finally:
        if futures:
            client.cancel(list(futures), force=True)
        client.close(timeout=CLOSE_TIMEOUT_S)


def local_cluster(workers: int):
    """A Dask cluster on this machine (the bench's and the tests'): a scheduler and ``workers``
    single-threaded worker processes on 127.0.0.1, ephemeral ports, no dashboard, and the
    local rule for lost runs (``distributed.scheduler.allowed-failures`` 1; ``worker-saturation``
    1.0, so a worker holds only the task it runs and a lost worker loses only that one).

    Returns
    -------
    distributed.LocalCluster
        Started; the caller closes it (``with local_cluster(2) as cluster: ...``).
    """
    import dask
    from distributed import LocalCluster

    settings = {"distributed.scheduler.allowed-failures": RETRIES, "distributed.scheduler.worker-saturation": 1.0}
    with dask.config.set(settings):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            scheduler_port=0, dashboard_address=None)
