"""Run the payloads of a sweep: in this process, on a local process pool, or on Dask.

Each executor takes an iterable of payloads (see :func:`uvms.sweep.worker.run_payload`) and
calls ``on_answer(answer)`` in the parent as each run ends, in the order they end. Only a few
runs are in flight at a time (twice the workers), so a sweep of any size holds a bounded number
of payloads and answers in memory; the answers are metrics only.

- ``run_serial``: one run after another in this process (``--workers 1``).
- ``run_local``: a ``ProcessPoolExecutor`` of ``workers`` spawned processes; each imports the
  simulator once in its initializer and then runs many payloads. A worker that dies (a crash,
  not an exception) fails the runs then in flight; the pool is started again for the rest.
- ``run_dask``: on the Dask scheduler at ``address``: each worker imports the simulator once
  (``Client.run(init_worker)``), tasks are submitted as payloads, not scenarios or results.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from uvms.sweep.worker import init_worker, run_payload

__all__ = ["run_serial", "run_local", "run_dask"]

Answer = dict[str, Any]


def _failed(payload: dict[str, Any], message: str) -> Answer:
    return {"run_id": payload["run_id"], "status": "failed", "error": message, "metrics": {}}


def run_serial(payloads: Iterable[dict[str, Any]], on_answer: Callable[[Answer], None]) -> None:
    """Every payload in this process, in order."""
    for payload in payloads:
        on_answer(run_payload(payload))


def run_local(
    payloads: Iterable[dict[str, Any]], workers: int, on_answer: Callable[[Answer], None]
) -> None:
    """The payloads on ``workers`` local processes (spawned, each initialised once)."""
    it: Iterator[dict[str, Any]] = iter(payloads)
    ctx = multiprocessing.get_context("spawn")
    exhausted = False
    while not exhausted:
        pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=init_worker)
        pending: dict[Future, dict[str, Any]] = {}
        broken = False
        try:
            while True:
                while not broken and len(pending) < 2 * workers:
                    payload = next(it, None)
                    if payload is None:
                        exhausted = True
                        break
                    try:
                        pending[pool.submit(run_payload, payload)] = payload
                    except BrokenProcessPool as exc:
                        on_answer(_failed(payload, f"worker process died: {exc}"))
                        broken = True
                if not pending:
                    break
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    payload = pending.pop(fut)
                    try:
                        on_answer(fut.result())
                    except BrokenProcessPool as exc:
                        on_answer(_failed(payload, f"worker process died: {exc}"))
                        broken = True
                    except Exception as exc:  # the payload could not be sent or returned
                        on_answer(_failed(payload, f"{type(exc).__name__}: {exc}"))
                if broken and not pending:
                    break
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)
        if not broken:
            break


def run_dask(
    payloads: Iterable[dict[str, Any]], address: str, on_answer: Callable[[Answer], None]
) -> None:
    """The payloads as tasks on the Dask scheduler at ``address`` (``tcp://host:port``).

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
        it = iter(payloads)
        owner: dict[str, dict[str, Any]] = {}

        def submit() -> Any:
            payload = next(it, None)
            if payload is None:
                return None
            fut = client.submit(run_payload, payload, pure=False)
            owner[fut.key] = payload
            return fut

        first = [f for f in (submit() for _ in range(slots)) if f is not None]
        if not first:
            return
        futures = as_completed(first, loop=client.loop)  # not the default client
        for fut in futures:
            payload = owner.pop(fut.key)
            try:
                on_answer(fut.result())
            except Exception as exc:  # a worker lost, a payload that did not travel
                on_answer(_failed(payload, f"{type(exc).__name__}: {exc}"))
            fut.release()
            nxt = submit()
            if nxt is not None:
                futures.add(nxt)
    finally:
        client.close()
