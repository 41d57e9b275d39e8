"""The spheres collision backend from Python: no false valid against FCL on the paper's scenes,
the robot's spheres contain its primitives, counters, threads, bad backend names."""
import threading

import numpy as np
import pytest

import simpnet
from simpnet import workspaces


def random_states(robot, n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper, size=(n, robot.dof))


@pytest.mark.parametrize("family", ["complex", "simple"])
def test_spheres_never_call_a_colliding_state_valid(robot, family):
    for seed in (1, 2):
        scene = workspaces.generate(family, seed)
        fcl = simpnet.CollisionChecker(robot, scene, backend="fcl")
        spheres = simpnet.CollisionChecker(robot, scene, backend="spheres")
        qs = random_states(robot, 2000, seed)
        exact, fast = fcl.is_valid_batch(qs), spheres.is_valid_batch(qs)
        assert not np.any(fast & ~exact)
        # Contacts are confirmed exactly: (almost) no FCL-valid state is rejected.
        assert (exact & ~fast).sum() <= 0.001 * exact.sum()
        # Single-state calls agree with the batch.
        assert [spheres.is_valid(q) for q in qs[:200]] == list(fast[:200])


@pytest.mark.parametrize("family", ["complex", "simple"])
def test_cover_is_conservative_and_rejects_some_fcl_valid_states(robot, family):
    scene = workspaces.generate(family, 3)
    fcl = simpnet.CollisionChecker(robot, scene, backend="fcl")
    cover = simpnet.CollisionChecker(robot, scene, backend="cover")
    assert cover.backend == "cover"
    qs = random_states(robot, 3000, 5)
    exact, fast = fcl.is_valid_batch(qs), cover.is_valid_batch(qs)
    assert not np.any(fast & ~exact)  # never valid where FCL collides
    assert 0 < (exact & ~fast).sum() < 0.3 * exact.sum()  # conservative, not by much
    assert [cover.is_valid(q) for q in qs[:200]] == list(fast[:200])
    free = qs[exact & fast]
    result = simpnet.plan(free[0], free[1], cover, planner="rrt-connect", time_limit=2.0, seed=1)
    if result.success:
        assert fcl.check_path(result.path, 0.01)


def test_random_oriented_boxes_and_cylinders_no_false_valid(robot):
    scene = workspaces.random_oriented_scene(3, 15)
    assert {ob["type"] for ob in scene.obstacles} == {"box", "cylinder"} and len(scene) == 15
    fcl = simpnet.CollisionChecker(robot, scene)
    spheres = simpnet.CollisionChecker(robot, scene, backend="spheres")
    qs = random_states(robot, 3000, 4)
    assert not np.any(spheres.is_valid_batch(qs) & ~fcl.is_valid_batch(qs))


def test_collision_spheres_contain_every_link_primitive(robot):
    spheres = robot.collision_spheres
    assert [s["link"] for s in spheres] == robot.link_names
    # The forearm tube: radius 0.055, length 0.3922, along the rotated z axis at (-0.1961, 0, 0.007).
    forearm = spheres[robot.link_names.index("forearm_link")]
    centers, radii = forearm["centers"], forearm["radii"]
    assert centers.shape == (len(radii), 3) and np.all(radii > 0)
    rng = np.random.default_rng(0)
    for _ in range(500):
        r, phi, t = 0.055 * np.sqrt(rng.uniform()), rng.uniform(0, 2 * np.pi), rng.uniform(-0.1961, 0.1961)
        # rpy (0, pi/2, 0): local z -> world -x... the tube runs along the link's x axis.
        p = np.array([-0.1961 + t, r * np.sin(phi), 0.007 + r * np.cos(phi)])
        assert np.any(np.linalg.norm(centers - p, axis=1) <= radii)
    for link in spheres:
        if len(link["radii"]):
            reach = np.linalg.norm(link["centers"] - link["bound_center"], axis=1) + link["radii"]
            assert np.all(reach <= link["bound_radius"] + 1e-9)


def test_counters_and_motion_on_spheres(robot):
    checker = simpnet.CollisionChecker(robot, simpnet.Scene(), backend="spheres")
    a = np.array([0.0, -1.2, 1.2, -1.57, -1.57, 0.0])
    b = a + np.array([1.0, 0, 0, 0, 0, 0])
    assert checker.check_motion(a, b, 0.01)
    counters = checker.counters
    assert counters["state_checks"] == 101 and counters["motion_checks"] == 1  # every state once
    # Nothing near a folded arm panning: clearance certificates decide most of its states.
    assert 50 < counters["certified_states"] < 101
    checker.reset_counters()
    assert checker.counters == {"state_checks": 0, "motion_checks": 0, "certified_states": 0}
    assert checker.backend == "spheres"
    assert simpnet.CollisionChecker(robot, simpnet.Scene()).backend == "spheres"  # the default


def test_concurrent_checks_agree(robot):
    scene = workspaces.generate("complex", 5)
    checker = simpnet.CollisionChecker(robot, scene, backend="spheres")
    qs = random_states(robot, 300, 9)
    expected = checker.is_valid_batch(qs)
    results = [None] * 4

    def work(t):
        results[t] = np.array([checker.is_valid(q) for q in qs])

    threads = [threading.Thread(target=work, args=(t,)) for t in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert np.array_equal(r, expected)


@pytest.mark.parametrize("bad", ["bullet", "", 3, None])
def test_unknown_backend_is_a_value_error_naming_backend(robot, bad):
    with pytest.raises(ValueError, match="backend"):
        simpnet.CollisionChecker(robot, simpnet.Scene(), backend=bad)


def test_cli_checker_option_picks_the_backend():
    from typer.testing import CliRunner

    from simpnet.cli import app

    runner = CliRunner()
    args = ["plan", "--start", "0,-1.5,1.5,0,0,0", "--goal", "1,-1.5,1.5,0,0,0", "--family", "simple",
            "--time-limit", "2"]
    for name in ("spheres", "cover", "fcl"):
        result = runner.invoke(app, args + ["--checker", name])
        assert result.exit_code in (0, 1), result.output
        assert '"status"' in result.output
    result = runner.invoke(app, args + ["--checker", "bullet"])
    assert result.exit_code != 0
    assert "backend" in str(result.exception) or "backend" in result.output
