"""Stopping ``simpnet collect`` and ``simpnet eval`` from outside (issue 17, items 7 and 8):
SIGINT (Ctrl-C), SIGTERM and SIGKILL to the command end it within 5 s, leave none of its
worker processes (nor multiprocessing's resource tracker) behind, and rerunning the command
completes to what an uninterrupted run gives."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from simpnet import eval as ev
from simpnet.data import CollectConfig, OracleConfig, collect, load_manifest, read_shard

REPO = Path(__file__).resolve().parents[2]
SIGNALS = [signal.SIGINT, signal.SIGTERM, signal.SIGKILL]


def _children(pid: int) -> dict[int, int]:
    """ppid of every process in /proc (state Z, reaped soon, counts as gone)."""
    table = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if fields[0] != "Z":
                table[int(entry)] = int(fields[1])
    return table


def _descendants(pid: int) -> set[int]:
    table = _children(pid)
    found, frontier = set(), {pid}
    while frontier:
        frontier = {c for c, p in table.items() if p in frontier} - found
        found |= frontier
    return found


def _alive(pids: set[int]) -> set[int]:
    table = _children(0)
    return {p for p in pids if p in table}


def _stop(cmd: list[str], started, sig: int) -> tuple[int, float]:
    """Run ``cmd``, wait until ``started()`` and it has 2 worker processes, send ``sig``; returns
    (exit status, seconds until it ended) once no process it started is left (5 s at most)."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=REPO)
    deadline = time.monotonic() + 120
    kids: set[int] = set()
    while time.monotonic() < deadline and proc.poll() is None:
        kids = _descendants(proc.pid)
        if started() and len(kids) >= 3:  # two workers and the resource tracker
            break
        time.sleep(0.02)
    assert proc.poll() is None, f"finished before the signal: {proc.stderr.read().decode()[-2000:]}"
    kids = _descendants(proc.pid)
    t0 = time.monotonic()
    os.kill(proc.pid, sig)
    try:
        code = proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail(f"still running 5 s after signal {sig}")
    seconds = time.monotonic() - t0
    while _alive(kids) and time.monotonic() - t0 < 5:
        time.sleep(0.05)
    assert not _alive(kids), f"left behind after signal {sig}: {_alive(kids)}"
    proc.stderr.close()
    return code, seconds


# ------------------------------------------------------------------ collect

ORACLE = OracleConfig(planner="rrt-star", min_iterations=300, max_iterations=5000, time_limit=5.0)
DATA = CollectConfig(families=("simple",), workspace_seeds=(0,), paths_per_workspace=20, shard_size=2,
                     seed=3, oracle=ORACLE)
COLLECT = [sys.executable, "-m", "simpnet.cli", "collect", "--family", "simple", "--workspaces", "1",
           "--paths", "20", "--shard-size", "2", "--seed", "3", "--planner", "rrt-star",
           "--min-iterations", "300", "--max-iterations", "5000", "--time-limit", "5", "--workers", "2"]


def _shards(root: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((root / "shards").glob("*.npz"))}


@pytest.fixture(scope="module")
def reference_data(tmp_path_factory):
    root = tmp_path_factory.mktemp("reference")
    collect(DATA, root, backend="serial", progress=False)
    return root


@pytest.mark.parametrize("sig", SIGNALS, ids=lambda s: s.name)
def test_a_signal_stops_collect_and_a_rerun_completes_it(reference_data, tmp_path, sig):
    out = tmp_path / "data"
    cmd = COLLECT + ["--out", str(out)]
    code, _ = _stop(cmd, lambda: len(list((out / "shards").glob("*.npz"))) >= 1, sig)
    on_disk = _shards(out)
    assert 1 <= len(on_disk) < len(_shards(reference_data)), "the signal came after all the work"
    if sig == signal.SIGINT:
        assert code == 130
        # the manifest is current: it lists every finished shard, and nothing half-written is left
        listed = [e["file"] for e in load_manifest(out)["shards"]]
        assert sorted(listed) == sorted(on_disk) and not load_manifest(out)["complete"]
        assert not list(out.rglob("*.tmp"))
    for name in on_disk:
        read_shard(out / "shards" / name)
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert _shards(out) == _shards(reference_data)
    assert load_manifest(out)["complete"]


# ------------------------------------------------------------------ eval

def _same(record: dict) -> tuple:
    """What a rerun must reproduce (times vary from run to run)."""
    return tuple(record[k] for k in ("environment", "query", "variant", "status", "seed", "time_limit",
                                     "solved", "cost", "path"))


@pytest.fixture(scope="module")
def signal_suite(tmp_path_factory):
    paper = ev.load_suite(REPO / "suites" / "paper.json").subset(30)
    suite = ev.Suite("signals", "eval stopped by signals", [paper.environment("complex-unseen")])
    return suite.save(tmp_path_factory.mktemp("suite") / "signals.json")


def _eval_cmd(suite: Path, out: Path) -> list[str]:
    return [sys.executable, "-m", "simpnet.cli", "eval", "--suite", str(suite), "--planner", "rrt-connect-1s",
            "--fixed-budget", "5", "--plan-resolution", "0.01", "--out", str(out), "--workers", "2",
            "--no-progress"]


@pytest.fixture(scope="module")
def reference_runs(signal_suite, tmp_path_factory):
    out = tmp_path_factory.mktemp("uninterrupted")
    done = subprocess.run(_eval_cmd(signal_suite, out), capture_output=True, text=True, cwd=REPO, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return sorted(_same(r) for r in ev.current_runs(out / "signals"))


@pytest.mark.parametrize("sig", SIGNALS, ids=lambda s: s.name)
def test_a_signal_stops_eval_and_a_rerun_completes_it(signal_suite, reference_runs, tmp_path, sig):
    out = tmp_path / "results"
    runs = out / "signals" / "runs.jsonl"
    cmd = _eval_cmd(signal_suite, out)
    code, _ = _stop(cmd, lambda: runs.is_file() and runs.read_bytes().count(b"\n") >= 1, sig)
    if sig == signal.SIGINT:
        assert code == 130
    got = len(ev.current_runs(out / "signals"))
    assert 1 <= got < len(reference_runs), "the signal came after all the work"
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert sorted(_same(r) for r in ev.current_runs(out / "signals")) == reference_runs
    assert len(ev.load_runs(out / "signals")) == len(reference_runs)  # nothing planned twice
