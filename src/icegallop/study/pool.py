"""Local worker processes for the studies: spawned, one BLAS thread each, stopped at once.

:func:`worker_pool` starts the processes as Dask starts its own (fresh interpreters, one
BLAS/OpenMP thread each, so that local and cluster runs give the same numbers bit for bit
and processes on every core do not oversubscribe them); :func:`as_finished` hands them
calls and yields each result as it arrives, answering Ctrl-C (or another thread's stop)
within 0.2 s by killing the workers — no queued call is computed after that. A worker
whose parent is killed ends itself within a second.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

from icegallop import interrupt

#: what Dask's worker processes set: one BLAS/OpenMP thread per process
SINGLE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                     "MKL_NUM_THREADS": "1"}


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """The environment of a spawned worker: one BLAS thread (the variables only take
    effect in processes started inside the block: BLAS reads them when it loads)."""
    saved = {k: os.environ.get(k) for k in SINGLE_THREAD_ENV}
    os.environ.update(SINGLE_THREAD_ENV)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def ignore_sigint() -> None:
    """A worker's start: it leaves Ctrl-C to the parent, which stops it (no half-hearted
    clean-up), and ends itself when the parent is gone (killed, so that it could not stop
    its workers: they would compute on for minutes)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, daemon=True, name="icegallop-parent-watch").start()


#: how often a worker looks whether its parent is still there [s]
PARENT_POLL_S = 1.0


def check_stop(stop: threading.Event | None) -> None:
    """Ctrl-C, or another thread's stop: a ``KeyboardInterrupt`` here."""
    interrupt.check()
    if stop is not None and stop.is_set():
        raise KeyboardInterrupt


@contextlib.contextmanager
def worker_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """``workers`` spawned processes; if the block raises (Ctrl-C, a failed call), they
    are killed at once and the queued calls are never run."""
    with single_threaded_blas():
        pool = ProcessPoolExecutor(max_workers=workers, initializer=ignore_sigint,
                                   mp_context=multiprocessing.get_context("spawn"))
    try:
        yield pool
    except BaseException:
        # the workers are killed and the pool's manager marks the queued calls as failed;
        # cancelling them as well would race with it (CPython's executor then raises
        # InvalidStateError in its thread)
        for proc in list(getattr(pool, "_processes", {}).values()):
            proc.terminate()
        pool.shutdown(wait=False)
        # the pool's manager thread sees its workers die and ends; waiting for it here
        # (briefly) keeps the interpreter's exit from writing to its closed pipe
        manager = getattr(pool, "_executor_manager_thread", None)
        if manager is not None:
            manager.join(2.0)
        raise
    pool.shutdown(wait=True)


def as_finished(pool: ProcessPoolExecutor, calls: Iterable[tuple[Callable, tuple]],
                stop: threading.Event | None = None) -> Iterator[tuple[int, Any]]:
    """Submit ``(function, args)`` calls in order and yield ``(index, result)`` as each
    finishes; a call's exception is raised here (and ends the pool's block)."""
    futures = {pool.submit(fn, *args): i for i, (fn, args) in enumerate(calls)}
    pending = set(futures)
    while pending:
        check_stop(stop)
        finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
        for fut in finished:
            yield futures[fut], fut.result()


__all__ = ["SINGLE_THREAD_ENV", "as_finished", "check_stop", "ignore_sigint",
           "single_threaded_blas", "worker_pool"]
