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
    # tool0 hangs off wrist_3_link on a fixed joint: it rides on it (one link per moving joint).
    assert robot.link_names[0] == "base_link" and robot.link_names[-1] == "wrist_3_link"
    assert len(robot.link_names) == 7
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
    sub = simpnet.Robot.from_urdf(str(path), base_link="l2")
    assert sub.dof == 5 and sub.joint_names == ["j3", "j4", "j5", "j6", "j7"]
    # A tip above moving joints would leave what they move unchecked.
    with pytest.raises(ValueError, match=r"joint 'j6' \(revolute\) moves link 'l6' off the chain"):
        simpnet.Robot.from_urdf(str(path), base_link="l2", tip_link="l5")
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
    with pytest.raises(ValueError, match=r"link '\w+'.*mesh file '.*x\.stl' cannot be opened"):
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
    assert [s["type"] for s in shapes[-1]] == ["cylinder"]  # wrist_3_link's (tool0 has none)
    with pytest.raises(ValueError, match=r"q: expected shape \(6,\)"):
        robot.link_frames(np.zeros(3))


# --- URDF trees: links on fixed joints ride on their moving ancestor ------------------------

DATA = Path(__file__).resolve().parents[1] / "data" / "urdf"


def world_shapes(robot, q):
    """(source link, world 4x4) of every checked shape at q."""
    frames = robot.link_frames(q)
    return [(s["link"], frames[s["frame_index"]] @ s["pose"]) for s in robot.collision_shapes]


def box_touching_tip(robot, q, link):
    """A scene with a 1 cm box just beyond `link`'s sphere (radius 6 mm) along its frame's z."""
    frames = robot.link_frames(q)
    (shape,) = [s for s in robot.collision_shapes if s["link"] == link]
    pose = frames[shape["frame_index"]] @ shape["pose"]
    scene = simpnet.Scene()
    scene.add_box(pose[:3, 3] + 0.009 * frames[shape["frame_index"]][:3, 2], [0.01] * 3, name="probe")
    return scene


def test_collision_shapes_lists_every_checked_shape(robot):
    shapes = robot.collision_shapes
    assert len(shapes) == sum(len(link) for link in robot.link_shapes)
    forearm = [s for s in shapes if s["link"] == "forearm_link"]
    assert [s["type"] for s in forearm] == ["cylinder", "cylinder"]
    cyl = forearm[1]
    assert cyl["frame"] == "forearm_link" and cyl["frame_index"] == robot.link_names.index("forearm_link")
    assert cyl["radius"] == pytest.approx(0.055) and cyl["length"] == pytest.approx(0.3922)
    assert cyl["pose"].shape == (4, 4)
    assert {s["link"] for s in shapes} <= set(robot.link_names)


def test_ur5_robotiq_loads_without_tip_and_checks_every_gripper_link():
    robot = simpnet.Robot.from_urdf(DATA / "ur5_robotiq.urdf")
    assert robot.dof == 6 and robot.tip_link == "wrist_3_link" and robot.link_names[0] == "world"
    gripper = [s for s in robot.collision_shapes if s["frame"] == "wrist_3_link" and s["link"] != "wrist_3_link"]
    assert len({s["link"] for s in gripper}) == 14  # ee_link and the gripper's 13 links
    q = np.array([0.0, -1.2, 1.2, -1.57, -1.57, 0.0])
    assert simpnet.CollisionChecker(robot, simpnet.Scene()).is_valid(q)
    scene = box_touching_tip(robot, q, "left_finger_tip")
    assert not simpnet.CollisionChecker(robot, scene).is_valid(q)
    # The box touches nothing else: without the finger tip's sphere the same state is valid.
    text = (DATA / "ur5_robotiq.urdf").read_text()
    start = text.index('<link name="left_finger_tip">')
    no_tip = text[:start] + '<link name="left_finger_tip"/>' + text[text.index("</link>", start) + 7:]
    assert simpnet.CollisionChecker(simpnet.Robot.from_urdf_string(no_tip), scene).is_valid(q)
    # tip_link="tool0" used to drop the gripper: it is still checked.
    to_tool0 = simpnet.Robot.from_urdf(DATA / "ur5_robotiq.urdf", tip_link="tool0")
    assert len(to_tool0.collision_shapes) == len(robot.collision_shapes)
    assert not simpnet.CollisionChecker(to_tool0, scene).is_valid(q)


TWO_FINGERS = """
  <joint name="palm_joint" type="fixed"><parent link="tip"/><child link="palm"/><origin xyz="0 0 0.03"/></joint>
  <link name="palm"><collision><geometry><box size="0.03 0.1 0.02"/></geometry></collision></link>
""" + "".join(f"""
  <joint name="{side}_joint" type="fixed"><parent link="palm"/><child link="{side}"/>
    <origin xyz="0 {y} 0.01" rpy="{r} 0 0"/></joint>
  <link name="{side}"><collision><origin xyz="0 0 0.025"/><geometry><box size="0.01 0.01 0.05"/></geometry></collision></link>
  <joint name="{side}_tip_joint" type="fixed"><parent link="{side}"/><child link="{side}_tip"/><origin xyz="0 0 0.056"/></joint>
  <link name="{side}_tip"><collision><geometry><sphere radius="0.006"/></geometry></collision></link>
""" for side, y, r in (("left", 0.045, -0.2), ("right", -0.045, 0.2))) + "</robot>"


def test_two_finger_gripper_on_fixed_joints(seven_dof_urdf):
    robot = simpnet.Robot.from_urdf_string(seven_dof_urdf.replace("</robot>", TWO_FINGERS))
    assert robot.dof == 7 and robot.tip_link == "palm"  # the palm branches into two fingers
    riders = {s["link"] for s in robot.collision_shapes if s["frame"] == "l7"}
    assert riders == {"l7", "tip", "palm", "left", "left_tip", "right", "right_tip"}
    q = np.zeros(7)
    q[1] = 1.0
    assert simpnet.CollisionChecker(robot, simpnet.Scene()).is_valid(q)
    for tip in ("left_tip", "right_tip"):
        assert not simpnet.CollisionChecker(robot, box_touching_tip(robot, q, tip)).is_valid(q), tip
    # The fingers are posed by the composed fixed transforms l7 -> tip -> palm -> finger -> tip.
    frames = robot.link_frames(q)
    (left,) = [s for s in robot.collision_shapes if s["link"] == "left_tip"]
    c, s_ = np.cos(-0.2), np.sin(-0.2)
    expected = np.array([0, 0.045, 0.1 + 0.03 + 0.01]) + np.array([0, -s_ * 0.056, c * 0.056])
    np.testing.assert_allclose(left["pose"][:3, 3], expected, atol=1e-12)
    np.testing.assert_allclose((frames[7] @ left["pose"])[:3, 3], frames[7][:3, :3] @ expected + frames[7][:3, 3])


def test_merged_links_are_one_link_for_self_collision():
    robot = simpnet.Robot.from_urdf(DATA / "ur5_robotiq.urdf")
    skip = set(robot.self_collision_skip)
    n = len(robot.link_names)
    assert all(0 <= a < b < n for a, b in skip)
    assert all((i, i + 1) in skip for i in range(n - 1))
    names = robot.link_names
    assert (names.index("upper_arm_link"), names.index("wrist_3_link")) not in skip


def test_moving_joint_off_the_chain_is_refused(seven_dof_urdf):
    fingers = "".join(f"""<joint name="{f}_joint" type="prismatic"><parent link="l7"/><child link="{f}"/>
      <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
      <link name="{f}"><collision><geometry><sphere radius="0.01"/></geometry></collision></link>""" for f in ("f1", "f2"))
    xml = seven_dof_urdf.replace("</robot>", fingers + "</robot>")
    with pytest.raises(ValueError, match=r"end in several branches \(joints 'f1_joint' and 'f2_joint'\); pass tip_link"):
        simpnet.Robot.from_urdf_string(xml)
    with pytest.raises(ValueError, match=r"joint 'f2_joint' \(prismatic\) moves link 'f2' off the chain"):
        simpnet.Robot.from_urdf_string(xml, tip_link="f1")
