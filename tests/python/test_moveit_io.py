"""simpnet.io: MoveIt PlanningScene / MotionPlanRequest YAML; simpnet bench --moveit."""

import shutil
import subprocess
import sys

import numpy as np
import pytest
import yaml

import simpnet
from simpnet.io import load_moveit_request, load_moveit_scene
from simpnet.moveit_bench import moveit_problems


@pytest.fixture(scope="module")
def moveit_dir(data_dir):
    return data_dir / "moveit"


@pytest.fixture
def scene_msg(moveit_dir):
    return yaml.safe_load((moveit_dir / "scene0001.yaml").read_text())


@pytest.fixture
def request_msg(moveit_dir):
    return yaml.safe_load((moveit_dir / "request0001.yaml").read_text())


def _write(tmp_path, msg, name="msg.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(msg))
    return path


def _axis_z(quat_xyzw):
    x, y, z, w = quat_xyzw
    return np.array([2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)])


def test_scene_loads_the_expected_obstacles(moveit_dir):
    scene = load_moveit_scene(moveit_dir / "scene0001.yaml")
    obs = {o["name"]: o for o in scene.obstacles}
    assert list(obs) == ["wall", "pipe", "ball", "shelf/0", "shelf/1"]
    wall = obs["wall"]
    assert wall["type"] == "box" and np.allclose(wall["center"], [-0.6, 0, 0.45])
    assert np.allclose(wall["size"], [0.2, 0.1, 0.4])
    pipe = obs["pipe"]  # object pose composed with the primitive pose
    assert pipe["type"] == "cylinder" and np.allclose(pipe["center"], [0.9, 0.8, 0.3])
    assert pipe["length"] == pytest.approx(0.5) and pipe["radius"] == pytest.approx(0.05)
    assert np.allclose(np.abs(_axis_z(pipe["quat_xyzw"])), [1, 0, 0], atol=1e-9)
    ball = obs["ball"]  # an all-zero quaternion is the identity
    assert ball["type"] == "sphere" and ball["radius"] == pytest.approx(0.1)
    assert np.allclose(ball["center"], [0.6, -0.8, 0.9])
    assert np.allclose(obs["shelf/1"]["center"], [0.7, 0, 0.5])


def test_scene_round_trip_from_the_message_definition(tmp_path):
    """A scene written from fields (type names, rotated box) loads to the same poses and sizes."""
    c, s = np.cos(0.3), np.sin(0.3)
    msg = {"world": {"collision_objects": [
        {"header": {"frame_id": "base_link"}, "id": "tilted",
         "pose": {"position": {"x": 0.5, "y": 0.0, "z": 0.2},
                  "orientation": {"x": 0.0, "y": 0.0, "z": float(np.sin(0.15)), "w": float(np.cos(0.15))}},
         "primitives": [{"type": "BOX", "dimensions": [0.1, 0.2, 0.3]}],
         "primitive_poses": [{"position": {"x": 0.1, "y": 0.0, "z": 0.0}}]}]}}
    scene = load_moveit_scene(_write(tmp_path, msg), planning_frame="base_link")
    box = scene.obstacles[0]
    assert np.allclose(box["center"], [0.5 + 0.1 * c, 0.1 * s, 0.2])
    assert np.allclose(box["size"], [0.1, 0.2, 0.3])
    assert np.allclose(np.abs(box["quat_xyzw"]), [0, 0, np.sin(0.15), np.cos(0.15)])
    with pytest.raises(ValueError, match="'tilted'.*base_link"):
        load_moveit_scene(_write(tmp_path, msg))  # base_link is not the planning frame here


@pytest.mark.parametrize("edit, match", [
    (lambda m: m["world"]["collision_objects"][0]["header"].update(frame_id="camera"), "'wall'.*camera"),
    (lambda m: m["world"]["collision_objects"][0].update(
        meshes=[{"triangles": [], "vertices": []}], mesh_poses=[{}]), "'wall'.*meshes"),
    (lambda m: m["world"]["collision_objects"][0].update(planes=[{"coef": [0, 0, 1, 0]}]), "planes"),
    (lambda m: m["world"]["collision_objects"][0]["primitives"][0].update(type=4), "CONE"),
    (lambda m: m["world"]["collision_objects"][0]["primitives"][0].update(type=9), "SolidPrimitive type"),
    (lambda m: m["world"]["collision_objects"][0]["primitives"][0].update(dimensions=[1, 2]), "3 dimensions"),
    (lambda m: m["world"]["collision_objects"][0].update(primitive_poses=[]), "primitive_poses"),
    (lambda m: m["world"]["collision_objects"][0].update(operation=1), "REMOVE"),
    (lambda m: m["world"]["collision_objects"][0].update(colour="red"), "'colour'"),
    (lambda m: m.update(worlds={}), "'worlds'"),
    (lambda m: m["world"]["octomap"]["octomap"].update(data=[1, 2, 3]), "octomap"),
    (lambda m: m["robot_state"].update(attached_collision_objects=[{"link_name": "tool0"}]), "attached"),
    (lambda m: m["world"]["collision_objects"][0]["primitive_poses"][0]["position"].update(x="far"), "finite number"),
    (lambda m: m["world"]["collision_objects"][0]["primitives"][0].update(dimensions=[0.2, -0.1, 0.4]), "size"),
])
def test_scene_refuses_what_it_cannot_represent(tmp_path, scene_msg, edit, match):
    edit(scene_msg)
    with pytest.raises(ValueError, match=match):
        load_moveit_scene(_write(tmp_path, scene_msg))


def test_scene_file_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_moveit_scene(tmp_path / "missing.yaml")
    (tmp_path / "bad.yaml").write_text("world: [unclosed")
    with pytest.raises(ValueError, match="YAML"):
        load_moveit_scene(tmp_path / "bad.yaml")
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(ValueError, match="mapping"):
        load_moveit_scene(tmp_path / "list.yaml")


def test_request_loads_start_and_goal_by_joint_name(robot, moveit_dir):
    start, goal = load_moveit_request(moveit_dir / "request0001.yaml", robot)
    assert np.allclose(start, [-1.2, -1.2, 1.2, -1.57, -1.57, 0.0])
    assert np.allclose(goal, [1.2, -1.2, 1.2, -1.57, -1.57, 0.3])


@pytest.mark.parametrize("edit, match", [
    (lambda m: m["start_state"]["joint_state"]["name"].__setitem__(0, "finger_joint"), "finger_joint"),
    (lambda m: m["goal_constraints"][0]["joint_constraints"][0].update(joint_name="torso_lift_joint"),
     "torso_lift_joint"),
    (lambda m: m["goal_constraints"][0]["joint_constraints"].pop(), "wrist_3_joint"),
    (lambda m: m["start_state"]["joint_state"]["position"].pop(), "positions"),
    (lambda m: m.update(goal_constraints=[]), "goal_constraints"),
    (lambda m: m["goal_constraints"][0].update(position_constraints=[{"link_name": "tool0"}]), "position_constraints"),
    (lambda m: m.update(planner="x"), "'planner'"),
])
def test_request_errors_name_the_joints(tmp_path, robot, request_msg, edit, match):
    edit(request_msg)
    with pytest.raises(ValueError, match=match):
        load_moveit_request(_write(tmp_path, request_msg), robot)
    with pytest.raises(ValueError, match="robot"):
        load_moveit_request(_write(tmp_path, request_msg), "ur5e")


def test_rrt_connect_solves_the_moveit_problem(robot, moveit_dir):
    scene = load_moveit_scene(moveit_dir / "scene0001.yaml")
    start, goal = load_moveit_request(moveit_dir / "request0001.yaml", robot)
    checker = simpnet.CollisionChecker(robot, scene)
    assert not checker.check_motion(start, goal, 0.05)  # the wall is in the way
    result = simpnet.plan(start, goal, checker, "rrt-connect", seed=0)
    assert result.success and checker.check_path(result.path, 0.01)


def test_problem_pairing(tmp_path, moveit_dir):
    for name in ("scene0001.yaml", "request0001.yaml"):
        shutil.copy(moveit_dir / name, tmp_path / name)
    shutil.copy(moveit_dir / "scene0001.yaml", tmp_path / "scene_0002.yml")
    shutil.copy(moveit_dir / "request0001.yaml", tmp_path / "request-2.yaml")
    (tmp_path / "scene_sensed0001.yaml").write_text("not read")
    assert [(n, s.name, r.name) for n, s, r in moveit_problems(tmp_path)] == [
        ("1", "scene0001.yaml", "request0001.yaml"), ("2", "scene_0002.yml", "request-2.yaml")]
    shutil.copy(moveit_dir / "scene0001.yaml", tmp_path / "scene0003.yaml")
    with pytest.raises(ValueError, match="scene0003.yaml has no request"):
        moveit_problems(tmp_path)
    with pytest.raises(ValueError, match="no scene/request pairs"):
        moveit_problems(_empty(tmp_path))
    with pytest.raises(FileNotFoundError):
        moveit_problems(tmp_path / "missing")


def _empty(tmp_path):
    d = tmp_path / "empty"
    d.mkdir()
    return d


def test_bench_moveit_writes_an_ompl_log(tmp_path, moveit_dir):
    problems = tmp_path / "problems"
    problems.mkdir()
    for name in ("scene0001.yaml", "request0001.yaml"):
        shutil.copy(moveit_dir / name, problems / name)
    shutil.copy(moveit_dir / "scene0001.yaml", problems / "scene0002.yaml")
    shutil.copy(moveit_dir / "request0001.yaml", problems / "request0002.yaml")
    log = tmp_path / "moveit.log"
    proc = subprocess.run([sys.executable, "-m", "simpnet.cli", "bench", "--moveit", str(problems),
                           "--planner", "rrt-connect", "--planner", "rrt-star", "--time-limit", "1",
                           "--out", str(log)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    text = log.read_text()
    assert "Experiment problems" in text and "2 planners" in text
    assert "environment|problem1|problem2" in text
    blocks = text.split("\nrrt-connect\n")[1].split("\n.\n")[0]
    runs = [line for line in blocks.splitlines() if line.endswith("; ") and line.count(";") == 13]
    assert len(runs) == 2 and all(r.split("; ")[1] == "1" for r in runs)  # both solved
    bad = subprocess.run([sys.executable, "-m", "simpnet.cli", "bench", "--robot", "x.urdf"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--moveit" in bad.stderr


def test_bench_moveit_refuses_a_scene_a_neural_planner_cannot_read_before_planning(tmp_path, moveit_dir):
    # The fixture's scene holds a cylinder; the networks read axis-aligned boxes only. The run
    # stops before any problem is planned (no log), with an error naming the file.
    problems = tmp_path / "problems"
    problems.mkdir()
    for name in ("scene0001.yaml", "request0001.yaml"):
        shutil.copy(moveit_dir / name, problems / name)
    log = tmp_path / "moveit.log"
    proc = subprocess.run([sys.executable, "-m", "simpnet.cli", "bench", "--moveit", str(problems),
                           "--planner", "rrt-connect", "--planner", "simpnet", "--out", str(log)],
                          capture_output=True, text=True)
    assert proc.returncode == 2, proc.stderr
    assert "scene0001.yaml" in proc.stderr and "axis-aligned boxes only" in proc.stderr
    assert "classical planners only" in proc.stderr
    assert not log.exists()
