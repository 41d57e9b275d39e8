"""simpnet.ik / ik_solutions, simpnet.Pose and pose goals in simpnet.plan."""

import numpy as np
import pytest

import simpnet


def _rotation_angle(q1, q2):
    q1, q2 = np.asarray(q1) / np.linalg.norm(q1), np.asarray(q2) / np.linalg.norm(q2)
    return 2 * np.arccos(min(1.0, abs(float(np.dot(q1, q2)))))


def test_ik_reaches_fk_poses_of_random_valid_states(robot, table_scene):
    """200 reachable poses (FK of random valid states); the full 1,000 run in bench/bench_ik.py."""
    checker = simpnet.CollisionChecker(robot, table_scene)
    rng = np.random.default_rng(0)
    states = rng.uniform(robot.lower, robot.upper, size=(2000, robot.dof))
    states = states[checker.is_valid_batch(states)][:200]
    assert len(states) == 200
    solved = 0
    for i, q in enumerate(states):
        position, quat = robot.ee_pose(q)
        sol = simpnet.ik(robot, position, quat, checker=checker, seed=i)
        if sol is None:
            continue
        reached, reached_quat = robot.ee_pose(sol)
        assert np.linalg.norm(reached - position) <= 1e-3
        assert _rotation_angle(reached_quat, quat) <= 0.01
        assert checker.is_valid(sol) and robot.in_bounds(sol)
        solved += 1
    assert solved >= 198  # >= 99 %


def test_position_only_initial_and_unreachable(robot):
    q = np.array([0.3, -1.0, 1.1, -1.5, -1.4, 0.2])
    position, quat = robot.ee_pose(q)
    sol = simpnet.ik(robot, position, seed=1)
    assert np.linalg.norm(robot.ee_position(sol) - position) <= 1e-4
    near = simpnet.ik(robot, position, quat, initial=q, attempts=1)
    assert np.allclose(near, q, atol=1e-6)
    assert simpnet.ik(robot, [3.0, 0, 0], seed=0, attempts=20) is None
    # Reproducible with a seed.
    assert np.array_equal(simpnet.ik(robot, position, quat, seed=5), simpnet.ik(robot, position, quat, seed=5))


def test_ik_with_a_checker_is_collision_free(robot):
    q = np.array([0.0, -1.2, 1.2, -1.57, -1.57, 0.0])
    position = robot.ee_position(q)
    blocked = simpnet.Scene()
    blocked.add_box(position, [0.1, 0.1, 0.1])
    checker = simpnet.CollisionChecker(robot, blocked)
    assert simpnet.ik(robot, position, seed=0, attempts=20) is not None
    assert simpnet.ik(robot, position, checker=checker, seed=0, attempts=20) is None


def test_ik_solutions_are_distinct(robot):
    position, quat = robot.ee_pose([0.4, -1.2, 1.2, -1.57, -1.57, 0.0])
    sols = simpnet.ik_solutions(robot, position, quat, seed=0, max_solutions=6, min_distance=0.5)
    assert 2 <= len(sols) <= 6 and sols.shape[1] == 6
    for i in range(len(sols)):
        assert np.linalg.norm(robot.ee_position(sols[i]) - position) <= 1e-4
        for j in range(i):
            assert np.linalg.norm(sols[i] - sols[j]) >= 0.5
    assert simpnet.ik_solutions(robot, [3.0, 0, 0], seed=0, attempts=5).shape == (0, 6)


def test_ik_bad_input(robot, seven_dof_urdf):
    with pytest.raises(ValueError, match="position"):
        simpnet.ik(robot, [0.1, 0.2])
    with pytest.raises(ValueError, match="position"):
        simpnet.ik(robot, [0.1, np.nan, 0.2])
    with pytest.raises(ValueError, match="quat_xyzw"):
        simpnet.ik(robot, [0.3, 0.2, 0.4], [0, 0, 0, 0])
    with pytest.raises(ValueError, match="attempts"):
        simpnet.ik(robot, [0.3, 0.2, 0.4], attempts=0)
    with pytest.raises(ValueError, match="initial"):
        simpnet.ik(robot, [0.3, 0.2, 0.4], initial=[0, 0])
    with pytest.raises(ValueError, match="seed"):
        simpnet.ik(robot, [0.3, 0.2, 0.4], seed=-1)
    other = simpnet.CollisionChecker(simpnet.Robot.from_urdf_string(seven_dof_urdf), simpnet.Scene())
    with pytest.raises(ValueError, match="checker"):
        simpnet.ik(robot, [0.3, 0.2, 0.4], checker=other)


def test_pose_validates_and_normalises():
    p = simpnet.Pose([0.1, 0.2, 0.3], [0, 0, 0, 2])
    assert np.allclose(p.quat_xyzw, [0, 0, 0, 1]) and p.position.shape == (3,)
    assert simpnet.Pose([0, 0, 1]).quat_xyzw is None
    with pytest.raises(ValueError, match="position"):
        simpnet.Pose([0, 1])
    with pytest.raises(ValueError, match="quat_xyzw"):
        simpnet.Pose([0, 0, 1], [0, 0, 0, 0])


def test_plan_to_a_pose_goal(robot, table_scene):
    start = np.array([-1.2, -1.2, 1.2, -1.57, -1.57, 0.0])
    target_q = np.array([1.2, -1.0, 1.0, -1.57, -1.57, 0.3])
    position, quat = robot.ee_pose(target_q)
    result = simpnet.plan(start, simpnet.Pose(position, quat), table_scene, "rrt-connect", seed=3)
    assert result.success and result.status == "solved"
    end_position, end_quat = robot.ee_pose(result.path[-1])
    assert np.linalg.norm(end_position - position) <= 1e-4
    assert _rotation_angle(end_quat, quat) <= 1e-3
    assert np.allclose(result.path[0], start)
    stats = result.stats
    assert stats["ik_solutions"] >= 1 and stats["goal_index"] == 0 and stats["ik_time"] > 0
    checker = simpnet.CollisionChecker(robot, table_scene)
    assert checker.check_path(result.path, 0.05)
    # The rule: the IK solution nearest to the start is planned to first.
    sols = simpnet.ik_solutions(robot, position, quat, checker, 3, initial=start, max_solutions=8)
    nearest = sols[np.argmin(np.linalg.norm(sols - start, axis=1))]
    assert np.allclose(result.path[-1], nearest)
    # Position only.
    loose = simpnet.plan(start, simpnet.Pose(position), table_scene, "rrt-connect", seed=3)
    assert loose.success and np.linalg.norm(robot.ee_position(loose.path[-1]) - position) <= 1e-4


def test_unreachable_pose_is_invalid_goal(table_scene):
    start = np.array([-1.2, -1.2, 1.2, -1.57, -1.57, 0.0])
    result = simpnet.plan(start, simpnet.Pose([3.0, 0, 0]), table_scene, "rrt-connect", seed=0,
                          ik_solutions=2)
    assert result.status == "invalid_goal" and not result.success
    assert "IK" in result.message and result.stats["ik_solutions"] == 0 and len(result.path) == 0
    with pytest.raises(ValueError, match="start"):
        simpnet.plan([0, 0], simpnet.Pose([0.3, 0, 0.4]), table_scene, "rrt-connect")


def test_plan_result_keyword_constructor():
    r = simpnet._core.PlanResult(status="solved", path=[[0.0, 0.0], [1.0, 0.0]], planning_time=0.5,
                                 cost=1.0, message="m", stats={"a": 2}, max_velocity=[1.0, 2.0])
    assert r.success and r.path.shape == (2, 2) and r.stats == {"a": 2} and r.message == "m"
    assert np.allclose(r.max_velocity, [1, 2])
    with pytest.raises(ValueError, match="status"):
        simpnet._core.PlanResult(status="great")
    with pytest.raises(ValueError, match="path"):
        simpnet._core.PlanResult(status="solved", path=[[0.0, 0.0]])
