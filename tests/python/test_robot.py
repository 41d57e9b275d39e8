import math
from pathlib import Path

import numpy as np
import pytest

import simpnet

A = [0, -0.425, -0.3922, 0, 0, 0]
D = [0.1625, 0, 0, 0.1333, 0.0997, 0.0996]
ALPHA = [math.pi / 2, 0, 0, math.pi / 2, -math.pi / 2, 0]


def dh(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d],
                     [0, 0, 0, 1]])


def dh_frames(q):
    """World frames 0..6 of the standard DH model."""
    frames = [np.eye(4)]
    for i in range(6):
        frames.append(frames[-1] @ dh(q[i], D[i], A[i], ALPHA[i]))
    return frames


def test_ur5e_metadata(robot):
    assert robot.name == "ur5e"
    assert robot.dof == 6
    assert robot.joint_names == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                 "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    np.testing.assert_allclose(robot.lower, -np.pi)
    np.testing.assert_allclose(robot.upper, np.pi)
    assert robot.base_link == "base_link" and robot.tip_link == "tool0"
    assert Path(robot.urdf_path).name == "ur5e.urdf" and Path(robot.urdf_path).is_file()
    assert robot.link_names[0] == "base_link" and robot.link_names[-1] == "tool0"
    assert "ur5e" in repr(robot)


def test_ee_matches_dh(robot, rng):
    for q in rng.uniform(-np.pi, np.pi, (500, 6)):
        np.testing.assert_allclose(robot.ee_position(q), dh_frames(q)[6][:3, 3], atol=1e-6)


def test_joint_positions_are_joint_origins(robot, rng):
    # Joint i rotates about z of DH frame i-1; its URDF origin is that frame shifted by d_i along
    # the axis (the regrouping in ur5e.urdf), so it lies on the DH joint axis.
    for q in rng.uniform(-np.pi, np.pi, (200, 6)):
        frames = dh_frames(q)
        nodes = robot.joint_positions(q)
        assert nodes.shape == (6, 3)
        for i in range(6):
            expected = frames[i] @ np.array([0, 0, D[i], 1])
            np.testing.assert_allclose(nodes[i], expected[:3], atol=1e-9)
        np.testing.assert_allclose(nodes[0], [0, 0, 0.1625], atol=1e-12)


def test_joint_positions_batch(robot, rng):
    Q = rng.uniform(-np.pi, np.pi, (7, 6))
    batch = robot.joint_positions_batch(Q)
    assert batch.shape == (7, 6, 3)
    for q, nodes in zip(Q, batch):
        np.testing.assert_allclose(nodes, robot.joint_positions(q))
    assert robot.joint_positions_batch(np.zeros((0, 6))).shape == (0, 6, 3)


@pytest.mark.parametrize("method", ["joint_positions", "ee_position", "in_bounds"])
@pytest.mark.parametrize("bad, message", [
    (np.zeros(5), r"q: expected shape \(6,\)"),
    (np.zeros((6, 1)), r"q: expected shape \(6,\)"),
    ([0, 0, 0, np.nan, 0, 0], "q: expected finite"),
    ([0, 0, 0, np.inf, 0, 0], "q: expected finite"),
    (["a"] * 6, "q: expected an array of numbers"),
    (None, "q: expected an array of numbers"),
])
def test_bad_configurations(robot, method, bad, message):
    with pytest.raises(ValueError, match=message):
        getattr(robot, method)(bad)


def test_batch_bad_shape(robot):
    with pytest.raises(ValueError, match=r"q: expected shape \(N, 6\)"):
        robot.joint_positions_batch(np.zeros((3, 5)))


def test_set_bounds_and_in_bounds():
    robot = simpnet.Robot.ur5e()
    assert robot.in_bounds(np.zeros(6))
    assert not robot.in_bounds(np.full(6, 3.5))
    robot.set_bounds(np.full(6, -4.0), np.full(6, 4.0))
    assert robot.in_bounds(np.full(6, 3.5))
    with pytest.raises(ValueError, match="lower < upper"):
        robot.set_bounds(np.zeros(6), np.zeros(6))
    # Bounds are per Robot object: a fresh one has the defaults.
    np.testing.assert_allclose(simpnet.Robot.ur5e().upper, np.pi)


def test_self_collision_skip_contains_adjacent(robot):
    skip = set(robot.self_collision_skip)
    for i in range(len(robot.link_names) - 1):
        assert (i, i + 1) in skip
    # The elbow can fold the wrist onto the shoulder: those pairs must stay checked.
    names = robot.link_names
    assert (names.index("upper_arm_link"), names.index("wrist_1_link")) not in skip




def test_seven_dof_urdf(tmp_path, seven_dof_urdf):
    path = tmp_path / "seven.urdf"
    path.write_text(seven_dof_urdf)
    robot = simpnet.Robot.from_urdf(path)
    assert robot.dof == 7 and robot.tip_link == "tip"
    np.testing.assert_allclose(robot.lower, -2.5)
    assert robot.joint_positions(np.zeros(7)).shape == (7, 3)
    sub = simpnet.Robot.from_urdf(str(path), base_link="l2", tip_link="l5")
    assert sub.dof == 3 and sub.joint_names == ["j3", "j4", "j5"]
    assert simpnet.Robot.from_urdf_string(seven_dof_urdf).urdf_path == ""


def test_urdf_errors(tmp_path, seven_dof_urdf):
    with pytest.raises(FileNotFoundError, match="no such file"):
        simpnet.Robot.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(ValueError, match="malformed URDF"):
        simpnet.Robot.from_urdf(bad)
    good = tmp_path / "seven.urdf"
    good.write_text(seven_dof_urdf)
    with pytest.raises(ValueError, match="tip_link: no link named 'nope'"):
        simpnet.Robot.from_urdf(good, tip_link="nope")
    with pytest.raises(ValueError, match="base_link: no link named 'nope'"):
        simpnet.Robot.from_urdf(good, base_link="nope")
    with pytest.raises(ValueError, match="is not below"):
        simpnet.Robot.from_urdf(good, base_link="l5", tip_link="l2")
    mesh = tmp_path / "mesh.urdf"
    mesh.write_text(seven_dof_urdf.replace('<cylinder radius="0.03" length="0.15"/>',
                                      '<mesh filename="x.stl"/>', 1))
    with pytest.raises(ValueError, match="mesh collision geometry"):
        simpnet.Robot.from_urdf(mesh)


def test_link_frames_and_shapes(robot, rng):
    q = rng.uniform(-np.pi, np.pi, 6)
    frames = robot.link_frames(q)
    assert frames.shape == (len(robot.link_names), 4, 4)
    np.testing.assert_allclose(frames[0], np.eye(4))
    np.testing.assert_allclose(frames[-1][:3, 3], robot.ee_position(q), atol=1e-12)
    for f in frames:
        np.testing.assert_allclose(f[:3, :3] @ f[:3, :3].T, np.eye(3), atol=1e-12)
    shapes = robot.link_shapes
    assert len(shapes) == len(robot.link_names)
    upper_arm = shapes[robot.link_names.index("upper_arm_link")]
    assert [s["type"] for s in upper_arm] == ["cylinder", "cylinder"]
    assert upper_arm[1]["radius"] == pytest.approx(0.06) and upper_arm[1]["length"] == pytest.approx(0.425)
    assert shapes[-1] == []  # tool0 has no geometry
    with pytest.raises(ValueError, match=r"q: expected shape \(6,\)"):
        robot.link_frames(np.zeros(3))
