"""Invariants as property tests (hypothesis), and concurrency.

* Every path any planner returns starts at the start, ends at the goal, stays in bounds and
  passes check_path at the requested resolution.
* Contraction never lengthens a path, keeps its ends and keeps a valid path valid.
* The same seed gives the same path.
* simpnet.plan and the checker from 8 threads give what one thread gives; the GIL is released
  around C++ work that does not call Python (another Python thread runs meanwhile).

Examples are few and problems small so the file stays well under 40 s; the profile is
derandomized so CI sees the same examples every run.
"""

from __future__ import annotations

import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import simpnet
from simpnet import _core, workspaces

THREADS = 8
PROFILE = settings(max_examples=30, deadline=None, derandomize=True,
                   suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


@pytest.fixture(scope="module")
def world():
    robot = simpnet.Robot.ur5e()
    scene = workspaces.generate("simple", 0)
    checker = simpnet.CollisionChecker(robot, scene)
    queries = workspaces.sample_queries(robot, scene, 40, seed=11, checker=checker)
    return robot, scene, checker, queries


def step_sampler(fraction: float = 0.5, noise: float = 0.2):
    """A Python sampler for the neural planner: part way to the target plus seeded noise."""
    def propose(features, q, target, boxes, mask, seed):
        rng = np.random.default_rng(seed)
        return (q + fraction * (target - q) + noise * rng.standard_normal(q.shape)).astype(np.float32)
    return propose


def assert_path_contract(checker, path, start, goal, resolution):
    robot = checker.robot
    assert path.ndim == 2 and path.shape[1] == robot.dof and len(path) >= 2
    np.testing.assert_array_equal(path[0], start)
    np.testing.assert_array_equal(path[-1], goal)
    assert np.all(path >= robot.lower) and np.all(path <= robot.upper)
    assert checker.check_path(path, resolution)


CLASSICAL = [("rrt-connect", {}), ("rrt-star", {"max_iterations": 400}),
             ("informed-rrt-star", {"max_iterations": 400}), ("bit-star", {"max_iterations": 60})]


@PROFILE
@given(data=st.data())
def test_classical_paths_keep_the_contract(world, data):
    robot, scene, checker, queries = world
    start, goal = queries[data.draw(st.integers(0, len(queries) - 1), label="query")]
    planner, options = data.draw(st.sampled_from(CLASSICAL), label="planner")
    resolution = data.draw(st.sampled_from([0.02, 0.05, 0.1]), label="resolution")
    seed = data.draw(st.integers(0, 2**32 - 1), label="seed")
    simplify = data.draw(st.booleans(), label="simplify")
    r = simpnet.plan(start, goal, checker, planner, time_limit=2.0, seed=seed, resolution=resolution,
                     simplify=simplify, **options)
    assert r.status in ("solved", "timeout", "failed")
    if r.success:
        assert_path_contract(checker, r.path, start, goal, resolution)
        assert r.cost == pytest.approx(simpnet.path_cost(r.path))
    else:
        assert r.path.shape == (0, robot.dof)


@PROFILE
@given(data=st.data())
def test_neural_paths_keep_the_contract(world, data):
    robot, scene, checker, queries = world
    start, goal = queries[data.draw(st.integers(0, len(queries) - 1), label="query")]
    resolution = data.draw(st.sampled_from([0.03, 0.05, 0.08]), label="resolution")
    kind = data.draw(st.sampled_from(["full", "relaxed", "none"]), label="feature_kind")
    r = _core.plan_neural(
        checker, start, goal, step_sampler(data.draw(st.floats(0.2, 0.9), label="fraction")),
        feature_kind=kind, time_limit=2.0, seed=data.draw(st.integers(0, 2**32 - 1), label="seed"),
        resolution=resolution, max_steps=60, proposals=data.draw(st.integers(1, 3), label="k"),
        try_direct=data.draw(st.booleans(), label="try_direct"),
        fallback=data.draw(st.booleans(), label="fallback"), fallback_time=0.5)
    assert r.message == ""
    if r.success:
        assert_path_contract(checker, r.path, start, goal, resolution)
    else:
        assert r.status in ("failed", "timeout") and r.path.shape == (0, robot.dof)


@PROFILE
@given(data=st.data())
def test_contraction_never_lengthens_and_keeps_validity(world, data):
    robot, scene, checker, queries = world
    n = data.draw(st.integers(1, 12), label="waypoints")
    unit = data.draw(st.lists(st.lists(st.floats(0, 1), min_size=robot.dof, max_size=robot.dof),
                              min_size=n, max_size=n), label="unit path")
    path = robot.lower + np.asarray(unit) * (robot.upper - robot.lower)
    if data.draw(st.booleans(), label="use a planned path"):
        start, goal = queries[data.draw(st.integers(0, len(queries) - 1), label="query")]
        r = simpnet.plan(start, goal, checker, "rrt-connect", time_limit=2.0, seed=1, simplify=False)
        if r.success:
            path = simpnet.interpolate_path(r.path, 0.3)
    resolution = data.draw(st.sampled_from([0.03, 0.05, 0.1]), label="resolution")
    out = _core.contract_path(checker, path, resolution)
    assert simpnet.path_length(out) <= simpnet.path_length(path) + 1e-9
    assert simpnet.path_cost(out) <= simpnet.path_cost(path) + 1e-9
    np.testing.assert_array_equal(out[0], path[0])
    np.testing.assert_array_equal(out[-1], path[-1])
    # A subsequence of the input, in order (greedy matching).
    j = 0
    for row in out:
        while j < len(path) and not np.array_equal(path[j], row):
            j += 1
        assert j < len(path), "contraction added a waypoint that is not in the input"
        j += 1
    if checker.check_path(path, resolution):
        assert checker.check_path(out, resolution)


@PROFILE
@given(data=st.data())
def test_the_same_seed_gives_the_same_path(world, data):
    robot, scene, checker, queries = world
    start, goal = queries[data.draw(st.integers(0, len(queries) - 1), label="query")]
    seed = data.draw(st.integers(0, 2**32 - 1), label="seed")
    a = simpnet.plan(start, goal, checker, "rrt-connect", time_limit=5.0, seed=seed)
    b = simpnet.plan(start, goal, checker, "rrt-connect", time_limit=5.0, seed=seed)
    assert a.status == b.status
    np.testing.assert_array_equal(a.path, b.path)
    # The optimising planners repeat too when an iteration budget (not the clock) ends them.
    c = simpnet.plan(start, goal, checker, "rrt-star", time_limit=30.0, seed=seed, max_iterations=200)
    d = simpnet.plan(start, goal, checker, "rrt-star", time_limit=30.0, seed=seed, max_iterations=200)
    assert c.status == d.status
    np.testing.assert_array_equal(c.path, d.path)
    sampler = step_sampler()
    e = _core.plan_neural(checker, start, goal, sampler, feature_kind="none", seed=seed,
                             max_steps=40, try_direct=False, time_limit=30.0)
    f = _core.plan_neural(checker, start, goal, sampler, feature_kind="none", seed=seed,
                             max_steps=40, try_direct=False, time_limit=30.0)
    assert e.status == f.status
    np.testing.assert_array_equal(e.path, f.path)


# ------------------------------------------------------------------ concurrency

def test_plans_from_8_threads_equal_one_thread(world):
    robot, scene, checker, queries = world
    problems = [(i, queries[i][0], queries[i][1]) for i in range(16)]

    def solve(problem):
        i, start, goal = problem
        r = simpnet.plan(start, goal, checker, "rrt-connect", time_limit=10.0, seed=1000 + i)
        return r.status, r.path

    serial = [solve(p) for p in problems]
    with ThreadPoolExecutor(THREADS) as pool:
        threaded = list(pool.map(solve, problems))

    def solve_fresh(problem):  # a checker per call, built concurrently, sharing the robot
        i, start, goal = problem
        own = simpnet.CollisionChecker(robot, scene)
        r = simpnet.plan(start, goal, own, "rrt-connect", time_limit=10.0, seed=1000 + i)
        return r.status, r.path

    with ThreadPoolExecutor(THREADS) as pool:
        fresh = list(pool.map(solve_fresh, problems))
    for (s0, p0), (s1, p1), (s2, p2) in zip(serial, threaded, fresh):
        assert s0 == s1 == s2
        np.testing.assert_array_equal(p0, p1)
        np.testing.assert_array_equal(p0, p2)


def test_neural_plans_from_8_threads_equal_one_thread(world):
    robot, scene, checker, queries = world
    sampler = step_sampler()

    def solve(i):
        start, goal = queries[i]
        r = _core.plan_neural(checker, start, goal, sampler, feature_kind="full", seed=i,
                                       max_steps=40, try_direct=False, time_limit=20.0)
        return r.status, r.path, r.message

    serial = [solve(i) for i in range(16)]
    with ThreadPoolExecutor(THREADS) as pool:
        threaded = list(pool.map(solve, range(16)))
    for (s0, p0, m0), (s1, p1, m1) in zip(serial, threaded):
        assert (s0, m0) == (s1, m1)
        np.testing.assert_array_equal(p0, p1)


def test_checker_from_8_threads_equals_one_thread(world):
    robot, scene, checker, queries = world
    rng = np.random.default_rng(5)
    qs = robot.lower + rng.random((4000, robot.dof)) * (robot.upper - robot.lower)
    pairs = [(qs[i], qs[i + 1]) for i in range(0, 400, 2)]
    expect_valid = checker.is_valid_batch(qs)
    expect_single = [checker.is_valid(q) for q in qs[:400]]
    expect_motion = [checker.check_motion(a, b, 0.05) for a, b in pairs]
    expect_fk = robot.joint_positions_batch(qs)

    def work(k):
        if k % 4 == 0:
            return "batch", checker.is_valid_batch(qs)
        if k % 4 == 1:
            return "single", [checker.is_valid(q) for q in qs[:400]]
        if k % 4 == 2:
            return "motion", [checker.check_motion(a, b, 0.05) for a, b in pairs]
        return "fk", robot.joint_positions_batch(qs)

    before = checker.counters["state_checks"]
    with ThreadPoolExecutor(THREADS) as pool:
        results = list(pool.map(work, range(4 * THREADS)))
    for kind, value in results:
        expected = {"batch": expect_valid, "single": expect_single, "motion": expect_motion,
                    "fk": expect_fk}[kind]
        np.testing.assert_array_equal(np.asarray(value), np.asarray(expected))
    # The atomic counters lose nothing under contention: each batch adds exactly len(qs).
    added = checker.counters["state_checks"] - before
    assert added >= THREADS * (len(qs) + 400)


def _longest_stall(call, seconds: float = 0.3) -> float:
    """Runs `call` over and over for `seconds` in a thread while this thread keeps waking up;
    returns the longest time this thread could not run, as a share of that time. The switch
    interval is raised meanwhile, so the calling thread hands the GIL over only where its C++
    work releases it: near 1 if the calls hold it, small if they release it (then only the
    scheduler delays this thread, by milliseconds even on a loaded machine), however short
    each call is."""
    stamps: list[float] = []
    window: list[float] = []
    done = threading.Event()

    def worker():
        window.append(time.perf_counter())
        while time.perf_counter() - window[0] < seconds:
            call()
        window.append(time.perf_counter())
        done.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(10.0)
    try:
        thread = threading.Thread(target=worker)
        thread.start()
        while not done.is_set():
            stamps.append(time.perf_counter())
            time.sleep(0.0005)
        thread.join()
    finally:
        sys.setswitchinterval(interval)
    t0, t1 = window
    moments = [t0] + [t for t in stamps if t0 < t < t1] + [t1]
    return max(b - a for a, b in zip(moments, moments[1:])) / (t1 - t0)


def test_the_gil_is_released_around_cpp_work(world):
    robot, scene, checker, queries = world
    rng = np.random.default_rng(9)
    qs = robot.lower + rng.random((60000, robot.dof)) * (robot.upper - robot.lower)
    long_path = simpnet.interpolate_path(np.stack([queries[0][0], queries[0][1]]), 0.5)
    calls = {
        "is_valid_batch": lambda: checker.is_valid_batch(qs),
        "joint_positions_batch": lambda: [robot.joint_positions_batch(qs) for _ in range(20)],
        "check_path": lambda: [checker.check_path(long_path, 0.0005) for _ in range(3)],
        "plan": lambda: simpnet.plan(queries[1][0], queries[1][1], checker, "rrt-star", time_limit=0.4, seed=2),
        "contract_path": lambda: [_core.contract_path(checker, simpnet.interpolate_path(long_path, 0.05), 0.001)
                                  for _ in range(2)],
    }
    for name, call in calls.items():
        stall = _longest_stall(call)
        assert stall < 0.5, f"{name}: Python could not run for {stall:.0%} of the call at a stretch (GIL held?)"
