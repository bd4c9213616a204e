"""Run the tasks of a sweep: in this process, on a local process pool, or on Dask.

A task is a chunk of runs (see :func:`uvms.sweep.worker.run_chunk`). Each executor takes
``tasks``, a function of the number of tasks it keeps in flight (twice the workers) that
returns an iterable of tasks, and calls ``on_answers(answers)`` in the parent with the answers
of a whole chunk as it ends, chunks in the order they end. The iterable is read lazily, one task
each time a slot frees, so a sweep of any size holds a bounded number of tasks and answers in
memory, and the next chunk's size may depend on the answers so far.

- ``run_serial``: one task after another in this process (``--workers 1``).
- ``run_local``: a ``ProcessPoolExecutor`` of ``workers`` processes (:func:`start_pool`):
  forked on Linux from a parent that has imported the simulator and loaded its kernels, else
  spawned, each importing the simulator once in its initializer; each then runs many tasks.
  A worker that dies (a crash, not an exception) takes its chunk with it: a chunk of several
  runs is run again one run per task, so that only the run that kills its worker is recorded
  as failed; the pool is started again for the rest.
- ``run_dask``: on the Dask scheduler at ``address``: each worker imports the simulator once
  (``Client.run(init_worker)``), tasks are submitted as chunks of small strings, not scenarios
  or results.
"""

from __future__ import annotations

import multiprocessing
import sys
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from uvms.sweep.worker import init_worker, run_chunk, task_run_ids

__all__ = ["start_pool", "run_serial", "run_local", "run_dask", "split_task"]

Answer = dict[str, Any]
Task = dict[str, Any]
OnAnswers = Callable[[list[Answer]], None]
Tasks = Callable[[int], Iterable[Task]]  # slots (tasks in flight) -> the tasks


def _failed(task: Task, message: str) -> list[Answer]:
    """Every run of ``task`` as failed with ``message``."""
    return [
        {"run_id": rid, "status": "failed", "error": message, "metrics": {}}
        for rid in task_run_ids(task)
    ]


def split_task(task: Task) -> list[Task]:
    """A task of n runs as n tasks of one run each (the same base, engine and folder)."""
    return [{**task, "runs": [run]} for run in task["runs"]]


def run_serial(tasks: Tasks, on_answers: OnAnswers) -> None:
    """Every task in this process, in order."""
    for task in tasks(1):
        on_answers(run_chunk(task))


def start_method() -> str:
    """How worker processes start: "fork" on Linux, where a forked worker inherits the
    simulator already imported and its kernels loaded in this process (the caller warms it,
    :func:`uvms.sweep.worker.warm_up`); "spawn" elsewhere (fork is unsafe on macOS), where
    each worker imports the simulator in its initializer."""
    return "fork" if sys.platform.startswith("linux") else "spawn"


def start_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes (:func:`start_method`), started now, so that spawned
    ones begin importing the simulator while the caller goes on (the pool otherwise starts
    a process only when a task is submitted)."""
    ctx = multiprocessing.get_context(start_method())
    pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=init_worker)
    for _ in range(workers):
        pool.submit(init_worker)  # starts the processes (spawn: one more per submission)
    return pool


def run_local(
    tasks: Tasks,
    workers: int,
    on_answers: OnAnswers,
    pool: ProcessPoolExecutor | None = None,
) -> None:
    """The tasks on ``workers`` local processes (spawned, each initialised once).

    pool: one from :func:`start_pool` to begin with (it is shut down here), or None.
    """
    it: Iterator[Task] = iter(tasks(2 * workers))
    retry: deque[Task] = deque()  # the runs of a chunk whose worker died, one run per task
    exhausted = False
    while True:
        if pool is None:
            pool = start_pool(workers)
        pending: dict[Future, Task] = {}
        broken = False

        def lost(task: Task, exc: BaseException) -> None:
            if len(task["runs"]) > 1:
                retry.extend(split_task(task))
            else:
                on_answers(_failed(task, f"worker process died: {exc}"))

        try:
            while True:
                while not broken and len(pending) < 2 * workers:
                    if retry:
                        task = retry.popleft()
                    else:
                        task = None if exhausted else next(it, None)
                        if task is None:
                            exhausted = True
                            break
                    try:
                        pending[pool.submit(run_chunk, task)] = task
                    except BrokenProcessPool as exc:
                        lost(task, exc)
                        broken = True
                if not pending:
                    break
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    task = pending.pop(fut)
                    try:
                        answers = fut.result()
                    except BrokenProcessPool as exc:
                        lost(task, exc)
                        broken = True
                        continue
                    except Exception as exc:  # the task could not be sent or returned
                        answers = _failed(task, f"{type(exc).__name__}: {exc}")
                    on_answers(answers)
                if broken and not pending:
                    break
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)
        pool = None
        if not broken or (exhausted and not retry):
            break


def run_dask(tasks: Tasks, address: str, on_answers: OnAnswers) -> None:
    """The tasks on the Dask scheduler at ``address`` (``tcp://host:port``).

    Raises ``ConnectionError`` naming the address when the scheduler cannot be reached.
    """
    from distributed import Client, as_completed

    try:
        client = Client(address, timeout="10s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ConnectionError(f"--scheduler {address}: cannot connect: {exc}") from None
    try:
        client.run(init_worker)
        slots = max(1, sum(client.nthreads().values())) * 2
        it = iter(tasks(slots))
        owner: dict[str, Task] = {}

        def submit() -> Any:
            task = next(it, None)
            if task is None:
                return None
            fut = client.submit(run_chunk, task, pure=False)
            owner[fut.key] = task
            return fut

        first = [f for f in (submit() for _ in range(slots)) if f is not None]
        if not first:
            return
        futures = as_completed(first, loop=client.loop)  # not the default client
        for fut in futures:
            task = owner.pop(fut.key)
            try:
                answers = fut.result()
            except Exception as exc:  # a worker lost, a task that did not travel
                answers = _failed(task, f"{type(exc).__name__}: {exc}")
            on_answers(answers)
            fut.release()
            nxt = submit()
            if nxt is not None:
                futures.add(nxt)
    finally:
        client.close()
