"""simpnet._pool: the worker pool of collect and eval (follow-up work, a job's error ends the
pool at once, workers die with their parent)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from simpnet import _pool


def square(x: int) -> int:
    return x * x


def fail_on_three(x: int) -> int:
    if x == 3:
        raise RuntimeError("job three failed")
    time.sleep(0.05 if x < 3 else 30)  # the slow ones must be killed, not waited for
    return x


def worker_pid(_: int) -> int:
    return os.getpid()


def test_follow_up_jobs_run_after_the_results_they_wait_for():
    # Job j readies j + 10 once its result is in (two generations), however the pool groups
    # the results into batches: the workers' timing decides that, not this test.
    seen: list[int] = []
    issued: set[int] = set()

    def follow_up():
        ready = [j + 10 for j in seen if j < 20 and j + 10 not in issued]
        issued.update(ready)
        return ready

    for job, result in _pool.run_jobs(square, [1, 2, 3], 2, follow_up=follow_up):
        assert result == job * job
        if job > 10:
            assert job - 10 in seen, f"follow-up {job} ran before the result it waits for"
        seen.append(job)
    assert sorted(seen) == [1, 2, 3, 11, 12, 13, 21, 22, 23]


def test_a_failing_job_ends_the_pool_at_once():
    t0 = time.monotonic()
    with pytest.raises(RuntimeError, match="job three failed"):
        list(_pool.run_jobs(fail_on_three, [1, 2, 3, 4, 5], 2))
    assert time.monotonic() - t0 < 20  # the 30 s jobs were killed


def mark_and_sleep(path: str) -> int:
    Path(path).write_text("started")
    time.sleep(0.3)
    return os.getpid()


def test_a_pool_whose_call_queue_stays_locked_is_still_closed(tmp_path):
    """A worker killed while it reads the call queue leaves the queue's lock held, and the other
    workers wait on it for ever (CI once hung so, in the killed-worker test). The parent holding
    the lock stands in for the dead worker here: run_jobs' close still ends the pool."""
    import multiprocessing
    import threading
    from concurrent.futures import ProcessPoolExecutor

    pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"))
    marker = tmp_path / "started"
    future = pool.submit(mark_and_sleep, str(marker))
    deadline = time.monotonic() + 60
    while not marker.exists() and time.monotonic() < deadline:  # the worker has read its job
        time.sleep(0.01)
    lock = pool._call_queue._rlock
    assert lock.acquire(timeout=10)
    try:
        pid = future.result(timeout=60)  # the worker now waits on the lock for its next job
        closer = threading.Thread(target=_pool._close, args=(pool,), kwargs={"timeout": 1.0}, daemon=True)
        closer.start()
        closer.join(timeout=30)
        assert not closer.is_alive(), "closing the pool hung"
        assert not Path(f"/proc/{pid}").exists() or \
            Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    finally:
        lock.release()


def test_closing_the_results_stops_the_workers():
    results = _pool.run_jobs(worker_pid, list(range(8)), 2)
    _, pid = next(results)
    results.close()  # joins the workers before it returns
    assert not Path(f"/proc/{pid}").exists()


CHILD = """
import threading, time
from simpnet import _pool

def sleeper(_):
    time.sleep(60)

if __name__ == "__main__":
    threading.Thread(target=lambda: list(_pool.run_jobs(sleeper, [0, 1], 2)), daemon=True).start()
    time.sleep(60)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_workers_die_with_a_killed_parent(tmp_path):
    """A SIGKILLed parent runs no cleanup: its workers must still go (issue 17, item 8)."""
    script = tmp_path / "parent.py"
    script.write_text(CHILD)
    parent = subprocess.Popen([sys.executable, str(script)])

    def children() -> list[int]:
        pids = []
        for entry in os.listdir("/proc"):
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            if int(fields[1]) == parent.pid and fields[0] != "Z":
                pids.append(int(entry))
        return pids

    deadline = time.monotonic() + 60
    while len(children()) < 3 and time.monotonic() < deadline:  # 2 workers + resource tracker
        time.sleep(0.05)
    kids = children()
    assert len(kids) >= 3
    parent.kill()
    parent.wait()
    deadline = time.monotonic() + 5
    alive = kids
    while alive and time.monotonic() < deadline:
        alive = [p for p in kids if Path(f"/proc/{p}").exists()
                 and Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"]
        time.sleep(0.05)
    assert not alive, f"left behind: {alive}"
