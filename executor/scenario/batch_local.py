"""The local backend: persistent worker processes, a per-job timeout, a clean Ctrl-C.

Each worker is a process started once (``spawn``) that imports the executor once
(:func:`executor.scenario.batch_rows.warm_up`) and then runs one job after another, sent
over a pipe. A job that outlasts the timeout has its worker killed (a run deep in PyBullet
or the planner cannot be stopped otherwise) and gets a row "timeout"; a new worker takes
the next job. Workers ignore SIGINT: on Ctrl-C (or a SIGINT to the batch alone) the batch
starts no new job, kills the running ones at once, and returns what finished.
"""

from __future__ import annotations

import multiprocessing
import signal
import threading
import time
from collections import deque
from collections.abc import Callable
from multiprocessing.connection import wait

from executor.scenario.batch_jobs import Job
from executor.scenario.batch_rows import new_row

GRACE = 2.0
"""s a killed worker is given to end after SIGTERM before SIGKILL."""


def _worker(connection) -> None:
    """A worker's loop: warm up, say so, then run each job received until None."""
    from executor.scenario.batch_rows import run_job, warm_up

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the batch decides when a worker stops
    warm_up()
    connection.send("ready")
    while (job := connection.recv()) is not None:
        connection.send(run_job(job))


class _Worker:
    """A worker process, its end of the pipe, and its job with the job's deadline."""

    def __init__(self, context) -> None:
        self.connection, child = context.Pipe()
        self.process = context.Process(target=_worker, args=(child,), daemon=True)
        # Started with SIGINT ignored, which it keeps through exec: a Ctrl-C in the
        # terminal, sent to every process of the group, cannot end it half-started.
        main = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
        try:
            self.process.start()
        finally:
            if main:
                signal.signal(signal.SIGINT, previous)
        child.close()
        self.ready = False
        self.job: Job | None = None
        self.deadline = float("inf")

    def send(self, job: Job, timeout: float | None) -> None:
        self.job = job
        self.deadline = float("inf") if timeout is None else time.monotonic() + timeout
        self.connection.send(job)

    def stop(self) -> None:
        """End the process now (SIGTERM, then SIGKILL after :data:`GRACE`)."""
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(GRACE)
            if self.process.is_alive():
                self.process.kill()
        self.process.join()
        self.connection.close()


def run_local(
    jobs: list[Job], workers: int, timeout: float | None, on_row: Callable[[dict], None]
) -> bool:
    """Run ``jobs`` on ``workers`` processes, calling ``on_row`` with each row as it ends.

    Returns True when interrupted (KeyboardInterrupt): no new job was started, the running
    ones were killed and have no row.
    """
    context = multiprocessing.get_context("spawn")
    pending = deque(jobs)
    pool = [_Worker(context) for _ in range(max(1, min(workers, len(jobs))))]
    try:
        while pending or any(w.job is not None for w in pool):
            for worker in pool:
                if worker.ready and worker.job is None and pending:
                    worker.send(pending.popleft(), timeout)
            deadline = min((w.deadline for w in pool), default=float("inf"))
            wait_for = None if deadline == float("inf") else max(0.0, deadline - time.monotonic())
            ready = wait([w.connection for w in pool], wait_for)
            kept = []
            for worker in pool:
                if worker.connection in ready:
                    alive = _receive(worker, on_row)
                elif time.monotonic() >= worker.deadline:
                    job, alive = worker.job, False
                    worker.stop()
                    on_row(new_row(job, "timeout", "", f"timeout: over {timeout:g} s"))
                else:
                    alive = True
                if alive or pending:
                    kept.append(worker if alive else _Worker(context))
            pool = kept
    except KeyboardInterrupt:
        return True
    finally:
        for worker in pool:
            worker.stop()
    return False


def _receive(worker: _Worker, on_row: Callable[[dict], None]) -> bool:
    """Take what ``worker`` sent: its readiness or a row. False when it died: its job, if
    any, gets a row "crashed"."""
    try:
        message = worker.connection.recv()
    except (EOFError, OSError):
        job = worker.job
        worker.stop()
        code = worker.process.exitcode
        if job is None:  # died while starting: a broken installation, not one object's fault
            message = f"a batch worker process ended while starting (exit code {code})"
            raise RuntimeError(message) from None
        on_row(new_row(job, "crashed", "error", f"the worker process ended (exit code {code})"))
        return False
    if message == "ready":
        worker.ready = True
    else:
        worker.job, worker.deadline = None, float("inf")
        on_row(message)
    return True
