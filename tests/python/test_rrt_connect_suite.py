"""Issue 3's acceptance check: RRTConnect on 200 seeded queries in unseen complex workspaces."""

import numpy as np

import simpnet
from simpnet import workspaces


def test_rrt_connect_solves_unseen_complex_queries():
    robot = simpnet.Robot.ur5e()
    solved = total = 0
    times = []
    for seed in workspaces.unseen_seeds(4):
        scene = workspaces.generate("complex", seed)
        checker = simpnet.CollisionChecker(robot, scene)
        for i, (start, goal) in enumerate(workspaces.sample_queries(robot, scene, 50, seed=seed,
                                                                    checker=checker)):
            # Planned and validated at the same fine resolution: a path planned at 0.05 rad can
            # clip an obstacle between its checked states.
            result = simpnet.plan(start, goal, checker, planner="rrt-connect", time_limit=1.0,
                                  seed=i, resolution=0.01)
            total += 1
            times.append(result.planning_time)
            if result.success:
                assert checker.check_path(result.path, resolution=0.01)
                np.testing.assert_array_equal(result.path[0], start)
                np.testing.assert_array_equal(result.path[-1], goal)
                solved += 1
    assert total == 200
    assert solved >= 198, f"RRTConnect solved {solved}/200 (median {np.median(times):.3f} s)"
