"""The worker pool of ``simpnet collect`` and ``simpnet eval``: ``spawn`` processes (``fork``
of a threaded process is unsafe) that die with their parent and ignore Ctrl-C (the parent
decides), restarted when a worker dies mid-job.

Contract for callers: a job is a pure function of its arguments and its result is recorded by
the caller only once it has returned, so a job cut off by a dead worker or an interruption is
simply run again later; nothing is lost or recorded twice.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import sys
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable, Iterable, Iterator, TypeVar

__all__ = ["POOL_RESTARTS", "die_with_parent", "ray_jobs", "run_jobs"]

Job = TypeVar("Job")

#: Fresh pools :func:`run_jobs` starts after a worker died (killed, out of memory) mid-job.
POOL_RESTARTS = 3

_log = logging.getLogger("simpnet.pool")


def die_with_parent(parent: int) -> None:
    """In a child process of ``parent`` (its pid): get SIGTERM when the parent dies (Linux
    ``PR_SET_PDEATHSIG``), so a killed parent leaves no worker (nor, once the workers are gone,
    multiprocessing's resource tracker) behind; and ignore SIGINT, so Ctrl-C in a terminal,
    which reaches the whole process group, is handled by the parent alone. A parent that died
    before this call (while the child was still starting) ends the child at once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        import ctypes  # noqa: PLC0415 - Linux only

        pr_set_pdeathsig = 1
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(pr_set_pdeathsig, signal.SIGTERM)
    if os.getppid() != parent:
        os._exit(1)


def _init_worker(parent: int, initializer: Callable[..., None] | None, initargs: tuple[Any, ...]) -> None:
    die_with_parent(parent)
    if initializer is not None:
        initializer(*initargs)


def _stop(pool: ProcessPoolExecutor) -> None:
    """End a pool now: queued jobs cancelled, running ones killed (their results are dropped,
    which the contract above makes safe), workers joined."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # no public API in 3.11
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)
        if process.is_alive():
            process.kill()
            process.join()
    pool.shutdown(wait=True, cancel_futures=True)


def _close(pool: ProcessPoolExecutor, timeout: float = 5.0) -> None:
    """End a pool whose jobs have all returned: each worker gets its sentinel and exits, and one
    still alive ``timeout`` seconds later is killed. A worker killed while it read the call queue
    leaves the queue's lock held, and the others then wait on it for ever: a plain
    ``shutdown(wait=True)`` would hang."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    manager = getattr(pool, "_executor_manager_thread", None)  # it joins the workers
    pool.shutdown(wait=False)
    for process in processes:
        process.join(timeout=timeout)
    for process in processes:
        if process.is_alive():
            _log.warning("worker %d did not exit with the pool; killed", process.pid)
            process.kill()
            process.join()
    if manager is not None:
        manager.join()


def run_jobs(fn: Callable[[Job], Any], jobs: Iterable[Job], workers: int, *,
             initializer: Callable[..., None] | None = None, initargs: tuple[Any, ...] = (),
             follow_up: Callable[[], Iterable[Job]] | None = None,
             restarts: int = POOL_RESTARTS) -> Iterator[tuple[Job, Any]]:
    """Yield ``(job, fn(job))`` as ``workers`` worker processes finish the jobs.

    ``initializer(*initargs)`` runs once in each worker. ``follow_up()`` is called after the
    caller has handled each batch of results and returns jobs to add (work that becomes ready
    as results come in). A worker that dies breaks the pool: the jobs not yet yielded run again
    in a fresh pool, up to ``restarts`` times, then BrokenProcessPool is raised. A job's
    exception, KeyboardInterrupt, or the caller closing the generator ends the pool at once:
    the workers are killed and joined before the exception leaves.
    """
    todo: dict[int, Job] = dict(enumerate(jobs))
    keys = iter(range(len(todo), 2**62))
    context = multiprocessing.get_context("spawn")
    for attempt in range(restarts + 1):
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_init_worker,
                                   initargs=(os.getpid(), initializer, initargs))
        try:
            futures: dict[Future, int] = {pool.submit(fn, job): key for key, job in todo.items()}
            while True:
                # Also on a restart: results yielded just before a worker died may have readied work.
                for job in (follow_up() if follow_up is not None else ()):
                    key = next(keys)
                    todo[key] = job
                    futures[pool.submit(fn, job)] = key
                if not futures:
                    break
                done, _ = wait(futures, return_when=FIRST_COMPLETED)
                # Results first: a broken pool fails every unfinished future at once.
                for future in sorted(done, key=lambda f: f.exception() is not None):
                    result = future.result()
                    yield todo.pop(futures.pop(future)), result
            _close(pool)
            return
        except BrokenProcessPool:
            _stop(pool)
            if attempt == restarts:
                raise
            _log.warning("a worker died; running %d unfinished job(s) in a fresh pool", len(todo))
        except BaseException:
            _stop(pool)
            raise


def ray_jobs(fn: Callable[..., Any], jobs: Iterable[Job], workers: int, *, shared: Any = None,
             follow_up: Callable[[], Iterable[Job]] | None = None) -> Iterator[tuple[Job, Any]]:
    """:func:`run_jobs` on Ray: each job a task of one CPU, ``fn(job)``, or ``fn(shared, job)``
    with ``shared`` stored once in Ray's object store. Joins the cluster ``RAY_ADDRESS`` names,
    else starts a local instance of ``workers`` CPUs (left running for the caller to shut down).
    Interrupted or closed, it cancels the tasks not yet returned."""
    try:
        import ray  # noqa: PLC0415 - an optional dependency
    except ImportError:
        raise RuntimeError("backend 'ray' needs Ray: pip install 'ray[default]'") from None
    if not ray.is_initialized():
        address = os.environ.get("RAY_ADDRESS")
        ray.init(address=address, num_cpus=None if address else max(1, workers), log_to_driver=False,
                 include_dashboard=False)
    remote = ray.remote(num_cpus=1)(fn)
    shared_ref = None if shared is None else ray.put(shared)
    pending: dict[Any, Job] = {}

    def submit(job: Job) -> None:
        pending[remote.remote(job) if shared_ref is None else remote.remote(shared_ref, job)] = job

    for job in jobs:
        submit(job)
    try:
        while True:
            for job in (follow_up() if follow_up is not None else ()):
                submit(job)
            if not pending:
                return
            (ref,), _ = ray.wait(list(pending), num_returns=1)
            result = ray.get(ref)
            yield pending.pop(ref), result
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise
