"""Classical (OMPL) planners: simpnet._core.plan_classical and simpnet.plan with their names."""

import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import simpnet
from simpnet import _core

OPTIMIZING = ("rrt-star", "informed-rrt-star", "bit-star")

# A fixed query in the complex workspace below: both ends valid, the straight segment collides.
START = np.array([2.841, -1.839, 1.988, -1.531, 0.553, 2.519])
GOAL = np.array([-0.324, -1.759, -1.194, 1.547, 1.065, 0.797])


def complex_scene():
    """SPEC section 2's complex family with the authors' unseen table layout."""
    scene = simpnet.Scene()
    scene.add_box([0, 0.6, -0.075], [2.0, 1.2, 0.1], name="table_left")
    scene.add_box([0, -0.6, -0.075], [2.0, 1.2, 0.1], name="table_right")
    for (x, y), size in [((0.6, 0.6), (0.30, 0.17, 0.10)), ((0.25, -0.7), (0.28, 0.28, 0.18)),
                         ((0.25, 0.6), (0.28, 0.17, 0.24)), ((0.4, 0.0), (0.30, 0.17, 0.10))]:
        scene.add_box([x, y, size[2] / 2], size)
    scene.add_box([0.15, -0.45, 0.55], [0.28, 0.28, 0.18], name="desktop_1")
    scene.add_box([0.15, 0.55, 0.55], [0.28, 0.28, 0.18], name="desktop_2")
    scene.add_box([0, 0, 0.8], [0.30, 0.17, 0.10], name="container_2")
    scene.add_box([-0.8, 0, 0.4], [0.5, 2.4, 1.0], name="wall")
    return scene


@pytest.fixture(scope="module")
def checker(robot):
    return simpnet.CollisionChecker(robot, complex_scene())


@pytest.fixture(scope="module")
def boxed_in():
    """An unsolvable query with valid ends: only the pan joint moves (the others are held within
    +-0.05 rad of a stretched-out pose), a pillar blocks the sweep between start and goal and the
    pan bounds forbid going round the other way."""
    robot = simpnet.Robot.ur5e()
    lower = np.full(6, -0.05)
    upper = np.full(6, 0.05)
    lower[0], upper[0] = -np.pi, np.pi
    robot.set_bounds(lower, upper)
    scene = simpnet.Scene()
    scene.add_box([-0.5, 0, 0.5], [0.1, 0.1, 1.0], name="pillar")
    start, goal = np.zeros(6), np.zeros(6)
    start[0], goal[0] = -1.0, 1.0
    return simpnet.CollisionChecker(robot, scene), start, goal


def test_fixed_query_is_hard(checker):
    assert checker.is_valid(START) and checker.is_valid(GOAL)
    assert not checker.check_motion(START, GOAL, 0.05)


def test_names():
    assert simpnet.PLANNERS == ("simpnet", "simpnet-relaxedfk", "mpnet", "kg-planner",
                                "rrt-connect", "rrt-star", "informed-rrt-star", "bit-star")
    assert tuple(_core.classical_planner_names()) == simpnet.planning.CLASSICAL_PLANNERS
    assert simpnet.planning.CLASSICAL_PLANNERS + simpnet.planning.NEURAL_PLANNERS == tuple(
        sorted(simpnet.PLANNERS, key=lambda p: p not in simpnet.planning.CLASSICAL_PLANNERS))


@pytest.mark.parametrize("planner", ["rrt-connect", *OPTIMIZING])
def test_each_planner_solves_with_a_valid_path(checker, planner):
    # Edges are checked at the planning resolution; plan at the resolution the test checks.
    result = simpnet.plan(START, GOAL, checker, planner, time_limit=0.5, seed=1, resolution=0.01)
    assert result.success and result.status == "solved"
    path = result.path
    assert path.shape[1] == 6 and path.shape[0] >= 3  # the direct segment collides
    assert np.array_equal(path[0], START) and np.array_equal(path[-1], GOAL)
    assert checker.check_path(path, resolution=0.01)
    assert result.cost == pytest.approx(simpnet.path_cost(path))
    for key in ("collision_checks", "motion_checks", "samples", "iterations", "simplified"):
        assert key in result.stats
    assert result.stats["collision_checks"] > 0 and result.stats["simplified"] == 1
    if planner == "rrt-connect":
        assert result.planning_time < 0.5  # stops at its first solution
    else:
        assert result.planning_time >= 0.5 * 0.99  # keeps improving until the budget is spent


def test_scene_and_default_robot(checker):
    result = simpnet.plan(START, GOAL, complex_scene(), "rrt-connect", time_limit=2.0, seed=2)
    assert result.success
    assert checker.check_path(result.path)  # the default resolution, 0.05


@pytest.mark.parametrize("planner", OPTIMIZING)
def test_optimizing_planners_improve_with_time(checker, planner):
    def median_cost(time_limit):
        costs = []
        for seed in range(3):
            r = _core.plan_classical(checker, START, GOAL, planner=planner, time_limit=time_limit,
                                     seed=seed, simplify=False)
            assert r.success and r.stats["simplified"] == 0
            costs.append(r.cost)
        return float(np.median(costs))

    # The best cost never rises and the longer runs see the same seeded start: <= is robust.
    assert median_cost(1.5) <= median_cost(0.2) + 1e-9


def test_informed_rrt_star_improves_clearly(checker):
    short = [_core.plan_classical(checker, START, GOAL, planner="informed-rrt-star", time_limit=0.2,
                                  seed=s, simplify=False).cost for s in range(2)]
    long = [_core.plan_classical(checker, START, GOAL, planner="informed-rrt-star", time_limit=1.5,
                                 seed=s, simplify=False).cost for s in range(2)]
    assert np.mean(long) < np.mean(short)


def test_same_seed_same_path(checker):
    first = _core.plan_classical(checker, START, GOAL, seed=7)
    again = _core.plan_classical(checker, START, GOAL, seed=7)
    # Other plans in between, seeded and not, with other planners, must not disturb the seed.
    _core.plan_classical(checker, START, GOAL, seed=8)
    _core.plan_classical(checker, START, GOAL)
    _core.plan_classical(checker, START, GOAL, planner="bit-star", time_limit=0.1)
    after = _core.plan_classical(checker, START, GOAL, seed=7)
    raw = _core.plan_classical(checker, START, GOAL, seed=7, simplify=False)
    raw_again = _core.plan_classical(checker, START, GOAL, seed=7, simplify=False)
    assert first.success
    assert first.path.tobytes() == again.path.tobytes() == after.path.tobytes()
    assert raw.path.tobytes() == raw_again.path.tobytes()
    other = _core.plan_classical(checker, START, GOAL, seed=8, simplify=False)
    assert other.path.tobytes() != raw.path.tobytes()


@pytest.mark.parametrize("planner", OPTIMIZING)
def test_optimizing_planners_repeat_with_seed_and_iteration_limit(checker, planner):
    runs = [_core.plan_classical(checker, START, GOAL, planner=planner, time_limit=10, seed=3,
                                 max_iterations=1000, simplify=False) for _ in range(2)]
    assert all(r.stats["iterations"] == 1000 for r in runs)
    if runs[0].success:
        assert runs[0].path.tobytes() == runs[1].path.tobytes()
    assert runs[0].status == runs[1].status


def test_four_threads_at_once(checker):
    seeds = [11, 12, 13, 14]
    sequential = [_core.plan_classical(checker, START, GOAL, seed=s) for s in seeds]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(lambda s: simpnet.plan(START, GOAL, checker, "rrt-connect",
                                                        time_limit=5.0, seed=s), seeds))
    for seq, par in zip(sequential, parallel):
        assert par.success and checker.check_path(par.path, resolution=0.05)
        assert par.path.tobytes() == seq.path.tobytes()  # threads do not disturb each other


@pytest.mark.parametrize("planner", ["rrt-connect", *OPTIMIZING])
def test_time_limit_honoured(boxed_in, planner):
    checker, start, goal = boxed_in
    assert checker.is_valid(start) and checker.is_valid(goal)
    began = time.perf_counter()
    result = simpnet.plan(start, goal, checker, planner, time_limit=0.2)
    wall = time.perf_counter() - began
    assert result.status == "timeout" and not result.success
    assert result.path.shape == (0, 6) and result.cost == 0
    assert 0.2 <= result.planning_time < 1.0 and wall < 1.0


def test_iteration_limit_without_solution_fails(boxed_in):
    checker, start, goal = boxed_in
    result = _core.plan_classical(checker, start, goal, time_limit=5.0, max_iterations=200)
    assert result.status == "failed" and result.stats["iterations"] == 200
    assert result.planning_time < 1.0


def test_rrt_connect_iterations_count_its_own_loops():
    # A free direct query takes RRTConnect one loop. OMPL's default projection once drew 100
    # samples in every plan's setup, which counted as iterations: such a plan reported 101, and
    # max_iterations below 100 failed before the first loop.
    robot = simpnet.Robot.ur5e()
    checker = simpnet.CollisionChecker(robot, simpnet.Scene())
    start = np.array([-1.0, -1.2, 1.2, -1.57, -1.57, 0.0])
    result = _core.plan_classical(checker, start, start + 0.3, time_limit=1.0, seed=1, max_iterations=5)
    assert result.success
    assert result.stats["iterations"] == result.stats["samples"] == 1


def test_seeded_plans_keep_their_streams(checker):
    # Dropping OMPL's default projection freed the sampler stream it took; a seed still gives the
    # path it gave before (this query and seed: 8 waypoints, cost 19.92796585130538 at 2d3b375,
    # where it reported 347 iterations, 100 of them the projection's samples).
    result = _core.plan_classical(checker, START, GOAL, time_limit=5.0, seed=7, simplify=False)
    assert result.success and len(result.path) == 8
    assert result.cost == pytest.approx(19.92796585130538, abs=1e-9)
    assert result.stats["iterations"] == 247


@pytest.mark.parametrize("seed, waypoints, cost, checks_before", [(3, 10, 19.723156257029903, 5873),
                                                                  (11, 7, 10.585175780214911, 2766)])
def test_the_simplifier_reuses_verdicts_and_keeps_its_path(checker, seed, waypoints, cost, checks_before):
    # While OMPL's simplifier runs, the validators remember verdicts (it asks some questions
    # again): the same simplified path as at 2d3b375, which asked the checker each time, with
    # fewer checks than it made then.
    result = _core.plan_classical(checker, START, GOAL, time_limit=5.0, seed=seed, simplify=True)
    assert result.success and result.stats["simplified"] == 1
    assert len(result.path) == waypoints and result.cost == pytest.approx(cost, abs=1e-9)
    assert result.stats["collision_checks"] < 0.95 * checks_before


def test_invalid_ends_are_statuses(checker):
    in_wall = np.zeros(6)  # stretched out along -x, into the wall behind the robot
    assert not checker.is_valid(in_wall)
    assert simpnet.plan(in_wall, GOAL, checker, "rrt-connect").status == "invalid_start"
    assert simpnet.plan(START, in_wall, checker, "rrt-star").status == "invalid_goal"
    outside = START.copy()
    outside[0] = 4.0  # a start outside the bounds is a status too
    result = simpnet.plan(outside, GOAL, checker, "rrt-connect")
    assert result.status == "invalid_start" and result.path.shape == (0, 6)


def test_misuse_raises_value_error(checker):
    outside = GOAL.copy()
    outside[1] = -4.0
    with pytest.raises(ValueError, match="goal"):
        simpnet.plan(START, outside, checker, "rrt-connect")
    with pytest.raises(ValueError, match="start"):
        simpnet.plan(START[:5], GOAL, checker, "rrt-connect")
    nan = GOAL.copy()
    nan[2] = np.nan
    with pytest.raises(ValueError, match="goal"):
        simpnet.plan(START, nan, checker, "bit-star")
    with pytest.raises(ValueError, match="start"):
        _core.plan_classical(checker, [[0.0] * 6], GOAL)
    with pytest.raises(ValueError, match="planner.*rrt-connect.*bit-star"):
        simpnet.plan(START, GOAL, checker, "prm")
    with pytest.raises(ValueError, match="planner.*rrt-connect"):
        _core.plan_classical(checker, START, GOAL, planner="rrtconnect")
    with pytest.raises(ValueError, match="time_limit"):
        simpnet.plan(START, GOAL, checker, "rrt-connect", time_limit=0)
    with pytest.raises(ValueError, match="resolution"):
        simpnet.plan(START, GOAL, checker, "rrt-connect", resolution=-0.1)
    with pytest.raises(ValueError, match="range"):
        simpnet.plan(START, GOAL, checker, "bit-star", range=0.5)
    with pytest.raises(ValueError, match="log_level"):
        simpnet.plan(START, GOAL, checker, "rrt-connect", log_level="loud")
    with pytest.raises(ValueError, match="max_iteration"):  # a typo is not silently ignored
        simpnet.plan(START, GOAL, checker, "rrt-connect", max_iteration=10)
    with pytest.raises(ValueError, match="model"):
        simpnet.plan(START, GOAL, checker, "rrt-star", model="model.pt")
    with pytest.raises(ValueError, match="robot"):
        simpnet.plan(START, GOAL, checker, "rrt-connect", robot=simpnet.Robot.ur5e())
    with pytest.raises(ValueError, match="scene"):
        simpnet.plan(START, GOAL, [[0, 0, 0, 1, 1, 1]], "rrt-connect")


def test_options_are_passed(checker):
    result = simpnet.plan(START, GOAL, checker, "rrt-connect", seed=4, simplify=False,
                          range=0.5, resolution=0.02, log_level="none")
    assert result.success and result.stats["simplified"] == 0
    assert checker.check_path(result.path, resolution=0.02)
    steps = np.linalg.norm(np.diff(result.path, axis=0), axis=1)
    assert steps.max() <= 0.5 + 1e-9  # range bounds every tree edge


def test_options_struct():
    options = _core.ClassicalPlannerOptions()
    assert (options.planner, options.time_limit, options.seed, options.resolution,
            options.simplify, options.range, options.max_iterations) == (
        "rrt-connect", 5.0, None, 0.05, True, 0.0, 0)
    options.seed = 3
    assert options.seed == 3 and "rrt-connect" in repr(options)


def test_simplify_path_shortens_a_valid_path_and_keeps_it_valid(checker):
    r = simpnet.plan(START, GOAL, checker, planner="rrt-connect", seed=4, simplify=False, resolution=0.01)
    assert r.success
    short = simpnet.simplify_path(checker, r.path, resolution=0.01, time_limit=1.0, seed=2)
    assert simpnet.path_cost(short) < r.cost and checker.check_path(short, 0.01)
    np.testing.assert_array_equal(short[0], START)
    np.testing.assert_array_equal(short[-1], GOAL)
    # Seeded: the same call gives the same path.
    np.testing.assert_array_equal(short, simpnet.simplify_path(checker, r.path, 0.01, 1.0, seed=2))
    # The direct segment cannot get shorter: it comes back as it was.
    free = np.array([[0.0, -1.5, 1.0, -1.0, 1.0, 0.0], [0.1, -1.5, 1.0, -1.0, 1.0, 0.0]])
    np.testing.assert_array_equal(simpnet.simplify_path(checker, free, 0.01, 0.1, seed=1), free)


def test_shortcut_path_shortens_on_the_cover_and_passes_both_checks(checker):
    r = simpnet.plan(START, GOAL, checker, planner="rrt-connect", seed=4, simplify=False, resolution=0.01)
    assert r.success and len(r.path) > 2
    short = simpnet.shortcut_path(checker, r.path, resolution=0.01, rounds=5, verify_resolution=0.002, seed=2)
    assert simpnet.path_cost(short) < r.cost
    assert checker.check_path(short, 0.01) and checker.check_path(short, 0.002)
    np.testing.assert_array_equal(short[0], START)
    np.testing.assert_array_equal(short[-1], GOAL)
    np.testing.assert_array_equal(short, simpnet.shortcut_path(checker, r.path, 0.01, 5, 0.002, seed=2))
    # The direct segment cannot get shorter: it comes back as it was.
    free = np.array([[0.0, -1.5, 1.0, -1.0, 1.0, 0.0], [0.1, -1.5, 1.0, -1.0, 1.0, 0.0]])
    np.testing.assert_array_equal(simpnet.shortcut_path(checker, free, 0.01, 1, seed=1), free)


def test_simplify_path_bad_input(checker):
    good = np.array([START, GOAL])
    for path, message in [(START[None], "path"), (np.zeros((3, 5)), "path"),
                          (np.array([START, [np.nan] * 6]), "path")]:
        with pytest.raises(ValueError, match=message):
            simpnet.simplify_path(checker, path)
    with pytest.raises(ValueError, match="time_limit"):
        simpnet.simplify_path(checker, good, time_limit=0.0)
    with pytest.raises(ValueError, match="resolution"):
        simpnet.simplify_path(checker, good, resolution=0.0)
