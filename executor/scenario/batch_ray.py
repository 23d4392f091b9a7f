"""The Ray backend: each job a Ray task, on this machine (``ray.init()``) or a cluster.

The task is :func:`executor.scenario.batch_rows.run_job`, the local workers' own, so a row
is the same on both backends but for its timing fields. Ray keeps its worker processes
for task after task, so each imports the executor once. At most ``workers`` tasks are in
flight: one that outlasts the timeout is cancelled (its worker killed) and gets a row
"timeout"; on Ctrl-C no new task is submitted and the running ones are cancelled.

Ray is an optional extra (``pip install -e ".[ray]"``): without it, :func:`run_ray` is a
one-line :class:`InputError`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

from executor.scenario.batch_jobs import Job
from executor.scenario.batch_rows import new_row
from fcgrasp.errors import InputError

MISSING_RAY = "--backend ray needs Ray, an optional extra: pip install -e '.[ray]'"


def _ray():
    """The ``ray`` module, or the one-line error that it is not installed."""
    try:
        import ray
    except ImportError:
        raise InputError(MISSING_RAY) from None
    return ray


def run_ray(
    jobs: list[Job],
    workers: int | None,
    timeout: float | None,
    on_row: Callable[[dict], None],
    address: str | None = None,
) -> bool:
    """Run ``jobs`` as Ray tasks, calling ``on_row`` with each row as it ends; True when
    interrupted. ``address`` None starts Ray on this machine with ``workers`` CPUs (default
    all); else it joins that cluster, and ``workers`` (default: the cluster's CPUs) caps
    the tasks in flight."""
    ray = _ray()
    from executor.scenario.batch_rows import run_job

    started_here = not ray.is_initialized()
    if started_here:
        options = {"num_cpus": workers} if address is None and workers else {}
        ray.init(
            address=address, include_dashboard=False, logging_level=logging.WARNING,
            log_to_driver=False, **options,
        )  # fmt: skip
    try:
        in_flight = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        task = ray.remote(num_cpus=1, max_retries=0)(run_job)
        return _drive(ray, task, jobs, in_flight, timeout, on_row)
    finally:
        if started_here:
            ray.shutdown()


def _drive(ray, task, jobs: list[Job], in_flight: int, timeout, on_row) -> bool:
    """Keep ``in_flight`` tasks running until every job has a row; True when interrupted."""
    pending = list(reversed(jobs))
    running: dict = {}  # object ref -> (job, deadline)
    try:
        while pending or running:
            while pending and len(running) < in_flight:
                job = pending.pop()
                deadline = float("inf") if timeout is None else time.monotonic() + timeout
                running[task.remote(job)] = (job, deadline)
            nearest = min(deadline for _, deadline in running.values())
            wait_for = None if nearest == float("inf") else max(0.0, nearest - time.monotonic())
            done, _ = ray.wait(list(running), num_returns=1, timeout=wait_for)
            for ref in done:
                job, _ = running.pop(ref)
                on_row(_row(ray, ref, job))
            now = time.monotonic()
            for ref in [r for r, (_, deadline) in running.items() if now >= deadline]:
                job, _ = running.pop(ref)
                ray.cancel(ref, force=True)
                on_row(new_row(job, "timeout", "", f"timeout: over {timeout:g} s"))
    except KeyboardInterrupt:
        for ref in running:
            ray.cancel(ref, force=True)
        return True
    return False


def _row(ray, ref, job: Job) -> dict:
    """The task's row; a task whose worker died (or that Ray failed) is "crashed"."""
    try:
        return ray.get(ref)
    except ray.exceptions.RayError as error:
        reason = f"{type(error).__name__}: {str(error).splitlines()[0] if str(error) else ''}"
        return new_row(job, "crashed", "error", reason)
