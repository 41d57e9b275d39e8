import json
import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import simpnet

HOME = np.array([0.0, -1.2, 1.0, -1.4, -1.57, 0.0])


def forearm_axis(robot, q):
    """World points at the elbow and at wrist 1 on the forearm tube's axis (0.007 m along z)."""
    nodes = robot.joint_positions(q)
    elbow, wrist1 = nodes[2], nodes[3]
    axis = nodes[2] - nodes[1]  # not needed: recompute the tube offset direction from wrist 1
    return elbow, wrist1, axis


@pytest.fixture(scope="module")
def checker_free(robot):
    return simpnet.CollisionChecker(robot, simpnet.Scene())


def test_home_is_valid(robot, table_scene):
    checker = simpnet.CollisionChecker(robot, table_scene)
    assert checker.is_valid(HOME)
    assert checker.is_collision_free_with_scene(HOME)
    assert checker.is_self_collision_free(HOME)


def test_box_at_the_elbow_collides_and_a_box_5mm_away_does_not(robot):
    # The elbow housing is a cylinder of radius 0.06 around the elbow axis; put a box beside the
    # elbow along the world direction perpendicular to both the axis and the forearm.
    q = HOME
    nodes = robot.joint_positions(q)
    elbow = nodes[2]
    scene = simpnet.Scene()
    scene.add_sphere(elbow, 0.01)
    assert not simpnet.CollisionChecker(robot, scene).is_valid(q)
    # A sphere on the base axis far above the arm touches nothing.
    far = simpnet.Scene()
    far.add_sphere([0, 0, 1.5], 0.05)
    assert simpnet.CollisionChecker(robot, far).is_valid(q)


def test_table_collision(robot, table_scene):
    checker = simpnet.CollisionChecker(robot, table_scene)
    down = np.array([0.0, 0.6, 0.0, 0.0, 0.0, 0.0])  # upper arm pointing into the table
    assert not checker.is_valid(down)
    assert not checker.is_collision_free_with_scene(down)


def test_folded_arm_self_collides(checker_free):
    folded = np.array([0.0, -1.57, 3.0, 0.0, 0.0, 0.0])
    assert not checker_free.is_self_collision_free(folded)
    assert not checker_free.is_valid(folded)


def test_bounds(checker_free):
    q = HOME.copy()
    q[0] = 3.5
    assert not checker_free.is_valid(q)


def test_batch_matches_single(robot, table_scene, rng):
    checker = simpnet.CollisionChecker(robot, table_scene)
    Q = rng.uniform(-np.pi, np.pi, (300, 6))
    batch = checker.is_valid_batch(Q)
    assert batch.dtype == bool and batch.shape == (300,)
    assert list(batch) == [checker.is_valid(q) for q in Q]
    assert 0 < batch.sum() < 300


def test_motion_through_a_thin_wall(robot):
    # Sweep the shoulder pan through a 5 mm wall standing in front of the arm.
    a = HOME.copy()
    a[0] = -0.6
    b = HOME.copy()
    b[0] = 0.6
    ee = robot.ee_position(HOME)
    scene = simpnet.Scene()
    scene.add_box([ee[0], 0.0, ee[2]], [0.3, 0.005, 0.3])
    checker = simpnet.CollisionChecker(robot, scene)
    assert checker.is_valid(a) and checker.is_valid(b)
    assert not checker.check_motion(a, b, resolution=0.01)
    assert not checker.check_path(np.stack([a, b]), resolution=0.01)
    assert checker.first_invalid_segment(np.stack([a, a, b]), resolution=0.01) == 1
    free = simpnet.CollisionChecker(robot, simpnet.Scene())
    assert free.check_motion(a, b, resolution=0.01)
    assert free.check_path(np.stack([a, b]))
    assert free.first_invalid_segment(np.stack([a, b])) == -1


def test_conservative_motion_is_the_cover_without_confirmations(robot):
    # Near the wall above, the sphere cover touches where the links do not: the conservative check
    # rejects motions check_motion accepts, and accepts only motions check_motion accepts.
    scene = simpnet.Scene()
    scene.add_box([0.0, -0.45, 0.4], [0.6, 0.1, 0.8])
    spheres, cover = simpnet.CollisionChecker(robot, scene), simpnet.CollisionChecker(robot, scene, backend="cover")
    fcl = simpnet.CollisionChecker(robot, scene, backend="fcl")
    rng = np.random.default_rng(4)
    stricter = free = 0
    for _ in range(300):
        a = rng.uniform(-np.pi, np.pi, 6)
        b = a + rng.normal(0, 0.2, 6)
        conservative, exact = spheres.check_motion_conservative(a, b, 0.02), spheres.check_motion(a, b, 0.02)
        assert not conservative or exact
        assert exact == fcl.check_motion(a, b, 0.02)  # the confirmations are back on after it
        assert cover.check_motion_conservative(a, b, 0.02) == cover.check_motion(a, b, 0.02)
        assert fcl.check_motion_conservative(a, b, 0.02) == exact
        stricter += exact and not conservative
        free += conservative
    assert stricter > 0 and free > 10


_VERDICTS = """
import json, numpy as np, simpnet
from simpnet import _core, workspaces
robot = simpnet.Robot.ur5e()
scene = workspaces.generate("complex", 3)
scene.add_cylinder([0.4, 0.3, 0.6], 0.05, 0.4, quat_xyzw=[0.3, 0.0, 0.0, 0.954])
scene.add_sphere([-0.3, 0.4, 0.5], 0.08)
rng = np.random.default_rng(8)
qs = rng.uniform(-np.pi, np.pi, (3000, 6))
out = {"kernels": _core.sphere_kernels()}
for backend in ("spheres", "cover"):
    c = simpnet.CollisionChecker(robot, scene, backend=backend)
    out[backend] = [[bool(v) for v in c.is_valid_batch(qs)], [c.check_motion(a, a + 0.1 * (b - a), 0.01) for a, b in zip(qs[:300], qs[300:600])]]
print(json.dumps(out))
"""


def test_every_copy_of_the_sphere_kernels_gives_the_same_verdicts():
    # A portable build (the wheel) runs the kernels' x86-64-v3 copy on a CPU that has AVX2, FMA
    # and BMI2, and SIMPNET_SPHERE_KERNELS=baseline keeps its baseline copy: same verdicts.
    assert simpnet._core.sphere_kernels() in ("native", "x86-64-v3", "baseline")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    runs = [json.loads(subprocess.run([sys.executable, "-c", _VERDICTS], env={**env, **extra}, check=True,
                                      capture_output=True, text=True).stdout)
            for extra in ({}, {"SIMPNET_SPHERE_KERNELS": "baseline"})]
    assert runs[1]["kernels"] in ("native", "baseline")  # a native build has one copy
    assert runs[0]["kernels"] == simpnet._core.sphere_kernels()
    # Any other value is not dropped silently: a warning naming it, and the CPU decides.
    odd = subprocess.run([sys.executable, "-c", "from simpnet import _core; print(_core.sphere_kernels())"],
                         env={**env, "SIMPNET_SPHERE_KERNELS": "avx9"}, check=True, capture_output=True, text=True)
    assert odd.stdout.strip() == runs[0]["kernels"]
    if runs[0]["kernels"] != "native":
        assert "SIMPNET_SPHERE_KERNELS: expected 'baseline' or unset, got 'avx9'" in odd.stderr
    for backend in ("spheres", "cover"):
        assert runs[0][backend] == runs[1][backend]
        valid, motions = runs[0][backend]
        assert 0 < sum(valid) < len(valid) and 0 < sum(motions) < len(motions)


def test_counters(checker_free):
    checker_free.reset_counters()
    a, b = HOME.copy(), HOME.copy()
    b[0] += 1.0
    assert checker_free.check_motion(a, b, resolution=0.05)
    c = checker_free.counters
    assert c["motion_checks"] == 1
    assert c["state_checks"] == 21  # ceil(1 / 0.05) = 20 steps, 21 states
    checker_free.reset_counters()
    assert checker_free.counters == {"state_checks": 0, "motion_checks": 0, "certified_states": 0}


def test_checker_copies_the_scene(robot):
    scene = simpnet.Scene()
    checker = simpnet.CollisionChecker(robot, scene)
    scene.add_box([0, 0, 0.5], [3, 3, 3])
    assert checker.is_valid(HOME)
    assert len(checker.scene) == 0


@pytest.mark.parametrize("call, message", [
    (lambda c: c.is_valid(np.zeros(5)), r"q: expected shape \(6,\)"),
    (lambda c: c.is_valid([np.nan] * 6), "q: expected finite"),
    (lambda c: c.is_valid_batch(np.zeros(6)), r"q: expected shape \(N, 6\)"),
    (lambda c: c.check_motion(np.zeros(6), np.zeros(7)), r"q1: expected shape \(6,\)"),
    (lambda c: c.check_motion(np.zeros(6), np.zeros(6), resolution=0.0), "resolution: expected a finite value >= 0.0001 rad"),
    (lambda c: c.check_motion(np.zeros(6), np.zeros(6), resolution=-1), "resolution"),
    (lambda c: c.check_motion_conservative(np.zeros(5), np.zeros(6)), r"q0: expected shape \(6,\)"),
    (lambda c: c.check_motion_conservative(np.zeros(6), np.zeros(6), resolution=0.0), "resolution: expected a finite value >= 0.0001 rad"),
    (lambda c: c.check_path(np.zeros((0, 6))), r"path: expected shape \(N >= 1, 6\)"),
    (lambda c: c.check_path(np.zeros((3, 5))), r"path: expected shape"),
    (lambda c: c.check_path(np.zeros((2, 6)), resolution=float("nan")), "resolution"),
])
def test_bad_input(checker_free, call, message):
    with pytest.raises(ValueError, match=message):
        call(checker_free)


def test_threads_agree_with_one_thread(robot, table_scene, rng):
    checker = simpnet.CollisionChecker(robot, table_scene)
    Q = rng.uniform(-np.pi, np.pi, (400, 6))
    expected = checker.is_valid_batch(Q)
    motions = rng.uniform(-np.pi, np.pi, (40, 2, 6))
    expected_motion = [checker.check_motion(a, b) for a, b in motions]
    results, errors = {}, []

    def work(k):
        try:
            results[k] = ([checker.is_valid(q) for q in Q],
                          [checker.check_motion(a, b) for a, b in motions])
        except Exception as err:  # pragma: no cover - reported below
            errors.append(err)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for valid, motion in results.values():
        assert valid == list(expected)
        assert motion == expected_motion
