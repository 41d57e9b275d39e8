"""Faults: a sampler that raises, returns NaN or garbage, or hangs past the time limit ends the
plan with a status and leaves the process healthy; the collector and the evaluator survive a
worker killed mid-task with nothing lost or duplicated; a model file for another robot or
feature kind is refused; planning 10,000 problems in one process does not grow memory.
"""

from __future__ import annotations

import json
import os
import signal
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import simpnet
from simpnet import _core, neural, workspaces

Q0 = np.array([-1.0, -1.2, 1.2, -1.57, -1.57, 0.0])
Q1 = np.array([1.0, -1.2, 1.2, -1.57, -1.57, 0.0])


@pytest.fixture(scope="module")
def robot():
    return simpnet.Robot.ur5e()


@pytest.fixture(scope="module")
def pillar(robot):
    """A pillar between Q0 and Q1: the direct segment collides, so the sampler is asked."""
    scene = simpnet.Scene()
    scene.add_box([-0.62, -0.13, 0.25], [0.12, 0.12, 0.5])
    return simpnet.CollisionChecker(robot, scene)


def toward(features, q, target, boxes, mask, seed):
    rng = np.random.default_rng(seed)
    return (q + 0.5 * (target - q) + 0.2 * rng.standard_normal(q.shape)).astype(np.float32)


class Flaky:
    """Answers like `toward` for the first `good` calls, then does `fault`."""

    def __init__(self, fault, good=0):
        self.fault, self.good, self.calls = fault, good, 0
        self.lock = threading.Lock()

    def __call__(self, *args):
        with self.lock:
            self.calls += 1
            calls = self.calls
        if calls <= self.good:
            return toward(*args)
        return self.fault(*args)


def boom(*args):
    raise RuntimeError("sampler exploded")


def hang(*args):
    time.sleep(0.4)
    return toward(*args)


SAMPLER_FAULTS = [
    ("raises", boom, 1, "sampler exploded"),
    ("raises-mid-plan", Flaky(boom, good=3), 1, "sampler exploded"),
    ("raises-value-error", lambda *a: int("x"), 1, "invalid literal"),
    ("raises-memory-error", lambda *a: (_ for _ in ()).throw(MemoryError("no memory")), 1, "no memory"),
    ("nan", lambda f, q, *a: np.full_like(q, np.nan), 2, "non-finite"),
    ("inf-mid-plan", Flaky(lambda f, q, *a: np.full_like(q, np.inf), good=2), 2, "non-finite"),
    ("wrong-shape", lambda f, q, *a: q[:, :3], 3, "expected shape"),
    ("wrong-rank", lambda f, q, *a: q[0], 3, "expected shape"),
    ("none", lambda *a: None, 3, "sampler output"),
    ("strings", lambda f, q, *a: np.full(q.shape, "x"), 3, "sampler output"),
    ("object", lambda *a: object(), 3, "sampler output"),
    ("declared-nan-error", lambda *a: (_ for _ in ()).throw(neural.SamplerOutputError("bad values", 2)), 2, "bad values"),
]


@pytest.mark.parametrize("name, sampler, code, text", SAMPLER_FAULTS, ids=[f[0] for f in SAMPLER_FAULTS])
def test_a_failing_sampler_ends_the_plan_with_a_status(pillar, name, sampler, code, text):
    r = _core.plan_neural(pillar, Q0, Q1, sampler, feature_kind="full", try_direct=False,
                                   seed=1, time_limit=5.0)
    assert r.status == "failed" and not r.success
    assert r.stats["sampler_error"] == code
    assert text in r.message
    assert r.path.shape == (0, 6)
    # The process is healthy: the same checker plans normally right after.
    ok = _core.plan_neural(pillar, Q0, Q1, toward, feature_kind="full", seed=1, time_limit=5.0)
    assert ok.success and ok.message == "" and pillar.check_path(ok.path)


@pytest.mark.parametrize("interruption", [KeyboardInterrupt, SystemExit, GeneratorExit])
@pytest.mark.parametrize("good", [0, 3])
def test_an_interrupted_sampler_interrupts_the_caller(pillar, interruption, good):
    """Ctrl-C inside the sampler is the caller's, not a failed plan: the same exception comes out
    of the plan call (not swallowed as status "failed"), and the process plans on normally."""
    def interrupt(*args):
        raise interruption("stop")

    sampler = Flaky(interrupt, good=good)
    with pytest.raises(interruption, match="stop"):
        _core.plan_neural(pillar, Q0, Q1, sampler, feature_kind="full", try_direct=False, seed=1,
                          time_limit=5.0)
    assert sampler.calls == good + 1  # ended at the interrupted call
    ok = _core.plan_neural(pillar, Q0, Q1, toward, feature_kind="full", seed=1, time_limit=5.0)
    assert ok.success and ok.message == ""


def test_wild_but_finite_proposals_are_only_bad_states(pillar):
    """1e30 rad is finite: the planner must treat it as an invalid state (not overflow the step
    count of a motion check, nor raise), and end with a status."""
    r = _core.plan_neural(pillar, Q0, Q1, lambda f, q, *a: np.full_like(q, 1e30),
                                   feature_kind="none", try_direct=False, max_steps=20,
                                   replan_attempts=1, seed=2, time_limit=5.0)
    assert r.status == "failed" and r.message == "" and r.stats["sampler_error"] == 0
    r = _core.plan_neural(pillar, Q0, Q1, lambda f, q, *a: np.full_like(q, -3e38),
                                   feature_kind="none", try_direct=False, max_steps=20, seed=2,
                                   time_limit=5.0, fallback=True, fallback_time=2.0)
    assert r.success and pillar.check_path(r.path)  # the fallback joined what the sampler could not


def test_a_hanging_sampler_is_cut_off_by_the_time_limit(pillar):
    r = _core.plan_neural(pillar, Q0, Q1, hang, feature_kind="none", try_direct=False,
                                   seed=3, time_limit=0.2, max_steps=10**6)
    assert r.status == "timeout" and r.message == ""
    # Overrun by at most one sampler call (0.4 s), plus scheduling slack.
    assert 0.2 <= r.planning_time < 0.2 + 0.4 + 0.5


def test_sampler_faults_from_8_threads_leave_the_process_healthy(pillar):
    threads_before = threading.active_count()
    faults = [boom, lambda f, q, *a: np.full_like(q, np.nan), lambda *a: None, toward]

    def run(i):
        return _core.plan_neural(pillar, Q0, Q1, faults[i % 4], feature_kind="full", try_direct=False,
                                 seed=i, time_limit=10.0)

    with ThreadPoolExecutor(8) as pool:
        results = list(pool.map(run, range(32)))
    for i, r in enumerate(results):
        if i % 4 == 3:
            assert r.success and r.message == ""
        else:
            assert r.status == "failed" and r.stats["sampler_error"] == [1, 2, 3][i % 4] and r.message
    assert threading.active_count() == threads_before


# ------------------------------------------------------------------ model files

@pytest.fixture(scope="module")
def models(tmp_path_factory):
    torch = pytest.importorskip("torch")

    class StepToward(torch.nn.Module):
        def forward(self, node_features, q, q_target, obstacles, obstacle_mask):
            return q + 0.5 * (q_target - q)

    folder = tmp_path_factory.mktemp("models")

    def write(name, **meta):
        meta = {"planner": "simpnet", "feature_kind": "full", "dof": 6, "robot": "ur5e", **meta}
        return neural.save_sampler(StepToward(), folder / name, neural.SamplerMetadata(**meta))

    return {
        "good": write("good.pt"),
        "panda": write("panda.pt", robot="panda", dof=7),
        "other-robot": write("other.pt", robot="kuka"),
        "relaxed": write("relaxed.pt", feature_kind="relaxed"),
        "mpnet": write("mpnet.pt", planner="mpnet", feature_kind="none"),
        "folder": folder,
    }


@pytest.mark.parametrize("model, planner, message", [
    ("panda", "simpnet", "trained for 7 joints, the robot has 6"),
    ("other-robot", "simpnet", "trained for robot 'kuka', the checker's robot is 'ur5e'"),
    ("relaxed", "simpnet", "reads 'relaxed' node features; planner 'simpnet' computes 'full'"),
    ("mpnet", "simpnet", "is a 'mpnet' sampler, not 'simpnet'"),
    ("good", "mpnet", "is a 'simpnet' sampler, not 'mpnet'"),
    ("good", "simpnet-relaxedfk", "is a 'simpnet' sampler"),
])
def test_a_model_for_another_robot_or_feature_kind_is_refused(pillar, models, model, planner, message):
    with pytest.raises(ValueError, match=message):
        simpnet.plan(Q0, Q1, pillar, planner, model=models[model])


def test_corrupted_model_files_raise_and_never_crash(models):
    data = Path(models["good"]).read_bytes()
    rng = np.random.default_rng(0)
    folder = models["folder"]
    variants = {"truncated-half": data[: len(data) // 2], "truncated-tail": data[:-20],
                "header-only": data[:64], "zeros": bytes(len(data))}
    for k in range(12):  # bytes flipped at random places (zip directory, pickle, code)
        damaged = bytearray(data)
        for i in rng.integers(0, len(data), size=8):
            damaged[i] ^= 0xFF
        variants[f"flipped-{k}"] = bytes(damaged)
    loaded = 0
    for name, content in variants.items():
        path = folder / f"{name}.pt"
        path.write_bytes(content)
        try:
            sampler = neural.TorchSampler(path)
        except ValueError as err:
            assert str(path) in str(err)
            continue
        loaded += 1  # a flip in slack bytes can leave a loadable file: then it must still work
        assert sampler.metadata.dof == 6
    assert loaded < len(variants)


# ------------------------------------------------------------------ workers killed mid-task

def _spawn_workers(parent: int) -> list[int]:
    """PIDs of multiprocessing spawn workers whose parent is `parent` (not the resource tracker)."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
            cmdline = Path(f"/proc/{entry}/cmdline").read_bytes()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == parent and b"spawn_main" in cmdline:
            pids.append(int(entry))
    return sorted(pids)


class WorkerKiller(threading.Thread):
    """Kills one pool worker of this process (SIGKILL) as soon as `ready()` is true, i.e. once
    the pool is past start-up and has finished some work but not all."""

    def __init__(self, ready, timeout=60.0):
        super().__init__(daemon=True)
        self.ready, self.timeout = ready, timeout
        self.killed: int | None = None
        self.progress_at_kill = None
        self.stop = threading.Event()

    def run(self):
        end = time.monotonic() + self.timeout
        while not self.stop.is_set() and time.monotonic() < end:
            progress = self.ready()
            workers = _spawn_workers(os.getpid())
            if progress and workers:
                os.kill(workers[-1], signal.SIGKILL)
                self.killed, self.progress_at_kill = workers[-1], progress
                return
            time.sleep(0.002)


def test_the_collector_survives_a_killed_worker(tmp_path):
    from simpnet.data import CollectConfig, OracleConfig, collect, load_manifest

    config = CollectConfig(families=("simple",), workspace_seeds=(0,), paths_per_workspace=24,
                           shard_size=2, seed=5,
                           oracle=OracleConfig(planner="rrt-star", min_iterations=300,
                                               max_iterations=5000, time_limit=5.0))
    reference = collect(config, tmp_path / "reference", backend="serial", progress=False)
    shards = tmp_path / "killed" / "shards"
    killer = WorkerKiller(lambda: len(list(shards.glob("*.npz"))) if shards.is_dir() else 0)
    killer.start()
    try:
        manifest = collect(config, tmp_path / "killed", backend="process", workers=2, progress=False)
    finally:
        killer.stop.set()
        killer.join()
    assert killer.killed is not None, "no worker was killed"
    assert killer.progress_at_kill < len(reference["shards"]), "the kill came after all the work"
    assert manifest["complete"] and manifest["paths"] == reference["paths"]
    assert [e["file"] for e in manifest["shards"]] == [e["file"] for e in reference["shards"]]
    assert [e["sha256"] for e in manifest["shards"]] == [e["sha256"] for e in reference["shards"]]
    for entry in reference["shards"]:
        assert (shards / entry["file"]).read_bytes() == \
            (tmp_path / "reference" / "shards" / entry["file"]).read_bytes()
    assert load_manifest(tmp_path / "killed")["shards"] == manifest["shards"]
    assert not list((tmp_path / "killed").rglob("*.tmp"))
    assert _spawn_workers(os.getpid()) == []  # no worker left behind


def test_the_evaluator_survives_a_killed_worker(tmp_path, robot):
    from simpnet.eval import EvalConfig, load_runs, run_eval
    from simpnet.eval.suites import Environment, Suite

    qs = workspaces.make_query_set(robot, "simple", 0, n=32, query_seed=7)
    suite = Suite("faults", "a worker is killed", [Environment("simple-seen", qs, "simple")])
    suite_path = tmp_path / "faults.json"
    suite.save(suite_path)
    config = EvalConfig(chunk_size=2, fixed_budget=2.0)
    options = dict(planners=["rrt-connect-1s"], progress=False, report=False, config=config)
    run_eval(str(suite_path), out_dir=tmp_path / "serial", workers=0, **options)
    runs = tmp_path / "killed" / "faults" / "runs.jsonl"

    def progress():
        return runs.read_bytes().count(b"\n") if runs.is_file() else 0

    killer = WorkerKiller(progress)
    killer.start()
    try:
        run_eval(str(suite_path), out_dir=tmp_path / "killed", workers=2, **options)
    finally:
        killer.stop.set()
        killer.join()
    assert killer.killed is not None, "no worker was killed"
    assert killer.progress_at_kill < len(qs), "the kill came after all the work"
    expected = load_runs(tmp_path / "serial" / "faults")
    got = load_runs(tmp_path / "killed" / "faults")
    keys = [(r["environment"], r["query"], r["variant"]) for r in got]
    assert len(keys) == len(set(keys)) == len(qs)  # nothing lost, nothing written twice
    by_key = {(r["environment"], r["query"], r["variant"]): r for r in expected}
    for r in got:
        want = by_key[(r["environment"], r["query"], r["variant"])]
        assert (r["status"], r["seed"], r["path"]) == (want["status"], want["seed"], want["path"])
    # A rerun resumes: everything is done, nothing is planned or written again.
    before = runs.read_bytes()
    run_eval(str(suite_path), out_dir=tmp_path / "killed", workers=2, **options)
    assert runs.read_bytes() == before
    assert _spawn_workers(os.getpid()) == []


# ------------------------------------------------------------------ memory

def _rss_bytes() -> int:
    with open("/proc/self/statm", encoding="ascii") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_planning_10000_problems_does_not_grow_memory(robot):
    checker = simpnet.CollisionChecker(robot, simpnet.Scene())
    rng = np.random.default_rng(0)
    # Cheap problems: nearby start/goal pairs around a folded-up arm, tiny time limits.
    starts = np.array([0.0, -1.2, 1.2, -1.57, -1.57, 0.0]) + rng.uniform(-0.5, 0.5, (64, 6))
    goals = starts + rng.uniform(-0.4, 0.4, (64, 6))
    statuses: dict[str, int] = {}
    rss_at_1000 = 0
    for i in range(10_000):
        if i == 1000:
            rss_at_1000 = _rss_bytes()
        k = i % 64
        r = simpnet.plan(starts[k], goals[k], checker, "rrt-connect", time_limit=0.02, seed=i,
                         resolution=0.1)
        checker.check_motion(starts[k], goals[k], 0.1)
        statuses[r.status] = statuses.get(r.status, 0) + 1
    growth = _rss_bytes() - rss_at_1000
    assert sum(statuses.values()) == 10_000
    # 9,000 plans: a leak of even 200 bytes a plan would show as 1.8 MB.
    assert growth < 1.5 * 2**20, f"RSS grew {growth / 2**20:.2f} MiB over 9,000 plans ({statuses})"
