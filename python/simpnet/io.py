"""MoveIt problems: ``moveit_msgs/PlanningScene`` and ``moveit_msgs/MotionPlanRequest`` YAML.

The YAML is the message as ``rostopic echo`` / ``ros2 topic echo`` (and MotionBenchMaker's
problem sets) write it: one mapping per message, field names as in the ``.msg`` definitions.

Scenes (``load_moveit_scene``): ``world.collision_objects``, each with ``primitives`` of type
BOX (1), SPHERE (2) or CYLINDER (3) (the number or the name), ``dimensions`` as
``shape_msgs/SolidPrimitive`` defines them (BOX_X, BOX_Y, BOX_Z; SPHERE_RADIUS;
CYLINDER_HEIGHT, CYLINDER_RADIUS, axis = local z), and ``meshes`` as ``shape_msgs/Mesh``
defines them (``vertices``: geometry_msgs/Point ``{x, y, z}``, or ``[x, y, z]``;
``triangles``: ``{vertex_indices: [i, j, k]}``), each becoming a mesh obstacle that collides
with its triangles. ``primitive_poses`` and ``mesh_poses`` (one per shape) are composed with
the object's ``pose`` (the field MoveIt 1.1+ and MoveIt 2 have; absent = identity). An
all-zero quaternion is the identity, as MoveIt reads it. Frames: only the planning frame is
supported (``header.frame_id`` empty, ``world``, ``/world``, or the ``planning_frame``
argument); anything else is a ValueError naming the object. A malformed mesh (an index out of
range, a triangle without 3 indices, a vertex without 3 coordinates, no triangles, a pose
count that differs from the mesh count) is a ValueError naming the object and the field. Not
supported, and refused rather than dropped: planes, cones and prisms, octomaps, objects
attached to the robot, and the REMOVE / MOVE operations. A key the message does not define is a ValueError naming it; the
fields it defines that say nothing about obstacles (robot_state's joint values, colours,
allowed collision matrix, padding, ...) are ignored.

Requests (``load_moveit_request``): the start from ``start_state.joint_state`` (``name``,
``position``), the goal from ``goal_constraints[0].joint_constraints`` (``joint_name``,
``position``); both must give every joint of the robot and no other (ValueError naming them).
Other goal constraints (position, orientation, visibility) are refused.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from simpnet import _core

__all__ = ["load_moveit_request", "load_moveit_scene"]

# Field names of the messages read here (ROS 1 and ROS 2 spellings where they differ).
_FIELDS = {
    "PlanningScene": {"name", "robot_state", "robot_model_name", "fixed_frame_transforms",
                      "allowed_collision_matrix", "link_padding", "link_scale", "object_colors",
                      "world", "is_diff"},
    "PlanningSceneWorld": {"collision_objects", "octomap"},
    "CollisionObject": {"header", "pose", "id", "type", "primitives", "primitive_poses", "meshes",
                        "mesh_poses", "planes", "plane_poses", "subframe_names", "subframe_poses",
                        "operation"},
    "SolidPrimitive": {"type", "dimensions", "polygon"},
    "Mesh": {"triangles", "vertices"},
    "MeshTriangle": {"vertex_indices"},
    "Pose": {"position", "orientation"},
    "Point": {"x", "y", "z"},
    "Quaternion": {"x", "y", "z", "w"},
    "Header": {"seq", "stamp", "frame_id"},
    "RobotState": {"joint_state", "multi_dof_joint_state", "attached_collision_objects", "is_diff"},
    "JointState": {"header", "name", "position", "velocity", "effort"},
    "MotionPlanRequest": {"workspace_parameters", "start_state", "goal_constraints",
                          "path_constraints", "trajectory_constraints", "reference_trajectories",
                          "pipeline_id", "planner_id", "group_name", "num_planning_attempts",
                          "allowed_planning_time", "max_velocity_scaling_factor",
                          "max_acceleration_scaling_factor", "cartesian_speed_end_effector_link",
                          "cartesian_speed_limited_link", "max_cartesian_speed"},
    "Constraints": {"name", "joint_constraints", "position_constraints", "orientation_constraints",
                    "visibility_constraints"},
    "JointConstraint": {"joint_name", "position", "tolerance_above", "tolerance_below", "weight"},
}
_PRIMITIVES = {1: "BOX", 2: "SPHERE", 3: "CYLINDER", 4: "CONE", 5: "PRISM"}
_PLANNING_FRAMES = {"", "world", "/world"}
_OPERATIONS = {0: "ADD", 1: "REMOVE", 2: "APPEND", 3: "MOVE"}


def _read_yaml(path: str | os.PathLike, what: str) -> dict:
    import yaml  # noqa: PLC0415 - only the MoveIt loaders need PyYAML

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"path: no such {what} file: {str(path)!r}")
    try:
        with path.open(encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except yaml.YAMLError as err:
        raise ValueError(f"{path}: not valid YAML: {err}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a {what} mapping, got {type(data).__name__}")
    return data


def _message(value: Any, kind: str, where: str) -> Mapping:
    """``value`` as a ``kind`` message: a mapping whose keys the message defines (None = {})."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f"{where}: expected a {kind} mapping, got {type(value).__name__}")
    unknown = sorted(str(k) for k in value if k not in _FIELDS[kind])
    if unknown:
        raise ValueError(f"{where}: {kind} has no field {', '.join(map(repr, unknown))}")
    return value


def _list(value: Any, where: str) -> list:
    if value is None:
        return []
    if not isinstance(value, list):
        raise ValueError(f"{where}: expected a list, got {type(value).__name__}")
    return value


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def _pose(value: Any, where: str) -> tuple[np.ndarray, np.ndarray]:
    """(position (3,), rotation matrix (3, 3)) of a geometry_msgs/Pose (absent = identity)."""
    msg = _message(value, "Pose", where)
    p = _message(msg.get("position"), "Point", f"{where}.position")
    o = _message(msg.get("orientation"), "Quaternion", f"{where}.orientation")
    position = np.array([_number(p.get(k, 0.0), f"{where}.position.{k}") for k in "xyz"])
    x, y, z, w = (_number(o.get(k, 1.0 if k == "w" and not o else 0.0), f"{where}.orientation.{k}")
                  for k in "xyzw")
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if norm == 0.0:  # MoveIt reads an all-zero quaternion as the identity
        x, y, z, w, norm = 0.0, 0.0, 0.0, 1.0, 1.0
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    rotation = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return position, rotation


def _quat_xyzw(rotation: np.ndarray) -> list[float]:
    """The unit quaternion of a rotation matrix (Shepperd's method)."""
    m = rotation
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    return [float(v) for v in q]


def _primitive_type(value: Any, where: str) -> str:
    if isinstance(value, str) and value.upper() in _PRIMITIVES.values():
        return value.upper()
    if isinstance(value, int) and not isinstance(value, bool) and value in _PRIMITIVES:
        return _PRIMITIVES[value]
    raise ValueError(f"{where}: expected a SolidPrimitive type (1 BOX, 2 SPHERE, 3 CYLINDER), "
                     f"got {value!r}")


def _add_object(scene: _core.Scene, obj: Any, where: str, frames: set[str]) -> None:
    msg = _message(obj, "CollisionObject", where)
    name = msg.get("id", "")
    if not isinstance(name, str) or not name:
        raise ValueError(f"{where}.id: expected a non-empty object id")
    where = f"{where} (object {name!r})"
    frame = _message(msg.get("header"), "Header", f"{where}.header").get("frame_id", "")
    if frame not in frames:
        raise ValueError(f"{where}: header.frame_id {frame!r} is not the planning frame; only "
                         f"objects in {sorted(frames)} are supported (no TF here)")
    operation = msg.get("operation", 0)
    op = _OPERATIONS.get(operation, operation) if isinstance(operation, int) else str(operation).upper()
    if op not in ("ADD", "APPEND"):
        raise ValueError(f"{where}: operation {operation!r} ({op}) is not supported; expected ADD "
                         "(0) or APPEND (2) in a scene file")
    if _list(msg.get("planes"), f"{where}.planes"):
        raise ValueError(f"{where}: has planes, which are not supported (only BOX, SPHERE and "
                         "CYLINDER primitives and meshes)")
    shapes = {}
    for field, poses_field in (("primitives", "primitive_poses"), ("meshes", "mesh_poses")):
        items = _list(msg.get(field), f"{where}.{field}")
        poses = _list(msg.get(poses_field), f"{where}.{poses_field}")
        if len(poses) != len(items):
            raise ValueError(f"{where}: {len(items)} {field} but {len(poses)} {poses_field}; "
                             f"expected one pose per {field[:-1]}")
        shapes[field] = list(zip(items, poses))
    object_p, object_r = _pose(msg.get("pose"), f"{where}.pose")
    primitives = shapes["primitives"]
    n_shapes = len(primitives) + len(shapes["meshes"])
    for k, (prim, pose) in enumerate(primitives):
        at = f"{where}.primitives[{k}]"
        pm = _message(prim, "SolidPrimitive", at)
        kind = _primitive_type(pm.get("type"), f"{at}.type")
        dims = [_number(v, f"{at}.dimensions") for v in _list(pm.get("dimensions"), f"{at}.dimensions")]
        p, r = _pose(pose, f"{where}.primitive_poses[{k}]")
        center = object_p + object_r @ p
        rotation = object_r @ r
        part = name if n_shapes == 1 else f"{name}/{k}"
        expected = {"BOX": 3, "SPHERE": 1, "CYLINDER": 2}.get(kind)
        if expected is None:
            raise ValueError(f"{at}: {kind} primitives are not supported (only BOX, SPHERE, CYLINDER)")
        if len(dims) != expected:
            raise ValueError(f"{at}: a {kind} needs {expected} dimensions, got {len(dims)}")
        if kind == "BOX":
            scene.add_box(center, dims, _quat_xyzw(rotation), part)
        elif kind == "SPHERE":
            scene.add_sphere(center, dims[0], part)
        else:  # CYLINDER_HEIGHT = 0, CYLINDER_RADIUS = 1
            scene.add_cylinder(center, dims[1], dims[0], _quat_xyzw(rotation), part)
    for k, (mesh, pose) in enumerate(shapes["meshes"]):
        p, r = _pose(pose, f"{where}.mesh_poses[{k}]")
        vertices, triangles = _mesh(mesh, f"{where}.meshes[{k}]")
        part = name if n_shapes == 1 else f"{name}/{len(primitives) + k}"
        try:
            scene.add_mesh(vertices, triangles, object_p + object_r @ p, _quat_xyzw(object_r @ r), part)
        except ValueError as err:
            raise ValueError(f"{where}.meshes[{k}]: {err}") from None


def _mesh(value: Any, where: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3), triangles (m, 3)) of a shape_msgs/Mesh, every index checked."""
    msg = _message(value, "Mesh", where)
    vertices = []
    for v, point in enumerate(_list(msg.get("vertices"), f"{where}.vertices")):
        at = f"{where}.vertices[{v}]"
        if isinstance(point, list):
            if len(point) != 3:
                raise ValueError(f"{at}: expected a Point {{x, y, z}} or [x, y, z], got {len(point)} values")
            vertices.append([_number(c, at) for c in point])
        else:
            p = _message(point, "Point", at)
            vertices.append([_number(p.get(c, 0.0), f"{at}.{c}") for c in "xyz"])
    triangles = []
    for t, triangle in enumerate(_list(msg.get("triangles"), f"{where}.triangles")):
        at = f"{where}.triangles[{t}].vertex_indices"
        if not isinstance(triangle, list):  # a MeshTriangle; a bare [i, j, k] is read too
            triangle = _message(triangle, "MeshTriangle", f"{where}.triangles[{t}]").get("vertex_indices")
        indices = _list(triangle, at)
        if len(indices) != 3:
            raise ValueError(f"{at}: expected 3 vertex indices, got {len(indices)}")
        for i in indices:
            if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < len(vertices):
                raise ValueError(f"{at}: expected indices in [0, {len(vertices)}) (the vertices "
                                 f"given), got {i!r}")
        triangles.append(indices)
    if not triangles:
        raise ValueError(f"{where}.triangles: expected at least one triangle")
    return (np.asarray(vertices, dtype=np.float64).reshape(-1, 3),
            np.asarray(triangles, dtype=np.int64).reshape(-1, 3))


def load_moveit_scene(path: str | os.PathLike, planning_frame: str | None = None) -> _core.Scene:
    """The obstacles of a ``moveit_msgs/PlanningScene`` YAML file as a ``Scene`` (module
    docstring: what is read, what is refused). ``planning_frame``: a frame id accepted besides
    "", "world" and "/world" (e.g. the robot's base link). Object ``id``s name the obstacles
    (``id/k`` for the k-th shape of an object with several: its primitives, then its meshes)."""
    data = _read_yaml(path, "PlanningScene")
    where = str(path)
    msg = _message(data, "PlanningScene", where)
    world = _message(msg.get("world"), "PlanningSceneWorld", f"{where}: world")
    octomap = world.get("octomap") or {}
    inner = octomap.get("octomap", {}) if isinstance(octomap, dict) else {}
    if isinstance(inner, dict) and inner.get("data"):
        raise ValueError(f"{where}: world.octomap has data; octomaps are not supported (only "
                         "collision objects)")
    state = _message(msg.get("robot_state"), "RobotState", f"{where}: robot_state")
    if _list(state.get("attached_collision_objects"), f"{where}: robot_state.attached_collision_objects"):
        raise ValueError(f"{where}: robot_state has attached_collision_objects; objects attached "
                         "to the robot are not supported")
    frames = set(_PLANNING_FRAMES) | ({planning_frame} if planning_frame else set())
    scene = _core.Scene()
    for i, obj in enumerate(_list(world.get("collision_objects"), f"{where}: world.collision_objects")):
        _add_object(scene, obj, f"{where}: world.collision_objects[{i}]", frames)
    return scene


def _joint_values(names: Any, values: Any, robot: _core.Robot, where: str) -> np.ndarray:
    names = _list(names, f"{where} names")
    values = [_number(v, f"{where} positions") for v in _list(values, f"{where} positions")]
    if len(names) != len(values):
        raise ValueError(f"{where}: {len(names)} joint names but {len(values)} positions")
    if len(set(names)) != len(names):
        raise ValueError(f"{where}: a joint is named twice")
    unknown = [n for n in names if n not in robot.joint_names]
    if unknown:
        raise ValueError(f"{where}: unknown joint names {unknown}; robot {robot.name!r} has "
                         f"{robot.joint_names}")
    given = dict(zip(names, values))
    missing = [n for n in robot.joint_names if n not in given]
    if missing:
        raise ValueError(f"{where}: no value for joints {missing} of robot {robot.name!r}")
    return np.array([given[n] for n in robot.joint_names])


def load_moveit_request(path: str | os.PathLike, robot: _core.Robot) -> tuple[np.ndarray, np.ndarray]:
    """(start, goal) joint vectors in ``robot.joint_names`` order from a
    ``moveit_msgs/MotionPlanRequest`` YAML file (module docstring)."""
    if not isinstance(robot, _core.Robot):
        raise ValueError(f"robot: expected a simpnet.Robot, got {type(robot).__name__}")
    data = _read_yaml(path, "MotionPlanRequest")
    where = str(path)
    msg = _message(data, "MotionPlanRequest", where)
    state = _message(msg.get("start_state"), "RobotState", f"{where}: start_state")
    joints = _message(state.get("joint_state"), "JointState", f"{where}: start_state.joint_state")
    start = _joint_values(joints.get("name"), joints.get("position"), robot,
                          f"{where}: start_state.joint_state")
    goals = _list(msg.get("goal_constraints"), f"{where}: goal_constraints")
    if not goals:
        raise ValueError(f"{where}: goal_constraints is empty; expected joint constraints")
    goal = _message(goals[0], "Constraints", f"{where}: goal_constraints[0]")
    for field in ("position_constraints", "orientation_constraints", "visibility_constraints"):
        if _list(goal.get(field), f"{where}: goal_constraints[0].{field}"):
            raise ValueError(f"{where}: goal_constraints[0] has {field}; only joint constraints "
                             "are supported (a pose goal: simpnet.Pose)")
    constraints = [_message(c, "JointConstraint", f"{where}: goal_constraints[0].joint_constraints[{i}]")
                   for i, c in enumerate(_list(goal.get("joint_constraints"),
                                               f"{where}: goal_constraints[0].joint_constraints"))]
    goal_q = _joint_values([c.get("joint_name") for c in constraints],
                           [c.get("position") for c in constraints], robot,
                           f"{where}: goal_constraints[0].joint_constraints")
    return start, goal_q
