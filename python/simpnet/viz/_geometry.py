"""Shared geometry for every renderer: inputs checked once, primitives turned into meshes.

A mesh here is ``(vertices (V, 3), faces list[tuple[int, ...]])`` with planar convex faces
(quads and triangles), outward-facing, in whatever frame the caller gives. Cylinders are
prisms with ``CYLINDER_SEGMENTS`` sides and spheres are UV spheres: coarse on purpose, these
are pictures of collision primitives, not of the real robot.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

CYLINDER_SEGMENTS = 16
SPHERE_RINGS = 6
SPHERE_SEGMENTS = 10

# Colours shared by the renderers (RGB in 0..1). The arm's orange is deliberately unlike any
# scene colour, so tests can find the arm in a picture by counting pixels of that hue.
ARM_RGB = (1.0, 0.55, 0.0)
START_RGB = (0.18, 0.62, 0.30)
GOAL_RGB = (0.85, 0.20, 0.15)
TRACE_RGB = (0.45, 0.15, 0.65)
OBSTACLE_RGB = (0.27, 0.51, 0.71)
FURNITURE_RGB = (0.72, 0.72, 0.70)

Mesh = tuple[np.ndarray, list[tuple[int, ...]]]


def as_path(path: Any, dof: int, name: str = "path") -> np.ndarray:
    """``path`` as a finite (N, dof) float array; a single configuration (dof,) is one row."""
    try:
        arr = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected an (N, {dof}) array of joint angles") from None
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != dof or arr.shape[0] < 1:
        raise ValueError(f"{name}: expected shape (N, {dof}) with N >= 1, got {np.shape(path)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or infinite values")
    return arr


def resolve_robot(robot: Any) -> Any:
    """The given robot, or the shipped UR5e when ``None``."""
    if robot is None:
        from simpnet import Robot

        return Robot.ur5e()
    if not hasattr(robot, "link_frames") or not hasattr(robot, "link_shapes"):
        raise ValueError(f"robot: expected a simpnet.Robot, got {type(robot).__name__}")
    return robot


def output_file(out: str | os.PathLike, suffixes: Sequence[str], name: str) -> Path:
    """``out`` as a Path with one of ``suffixes``; its folder is created."""
    if not isinstance(out, (str, os.PathLike)):
        raise ValueError(f"{name}: expected a file path, got {type(out).__name__}")
    out = Path(out)
    if out.suffix.lower() not in suffixes:
        raise ValueError(f"{name}: expected a file ending in {' or '.join(suffixes)}, got '{out.name}'")
    out.parent.mkdir(parents=True, exist_ok=True)
    return out


def cumulative_distance(path: np.ndarray) -> np.ndarray:
    """(N,) joint-space L2 distance from the first row, along straight segments (no wrapping)."""
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(steps)])


def densify(path: np.ndarray, resolution: float = 0.05) -> np.ndarray:
    """The path with every segment split into steps of at most ``resolution`` rad."""
    if len(path) < 2:
        return path.copy()
    from simpnet import interpolate_path

    return np.asarray(interpolate_path(path, resolution), dtype=float)


def resample(path: np.ndarray, count: int) -> np.ndarray:
    """``count`` configurations evenly spaced by joint-space distance along the path (ends kept)."""
    s = cumulative_distance(path)
    if s[-1] <= 0.0:
        return np.repeat(path[:1], count, axis=0)
    targets = np.linspace(0.0, s[-1], count)
    out = np.empty((count, path.shape[1]))
    for j in range(path.shape[1]):
        out[:, j] = np.interp(targets, s, path[:, j])
    return out


def key_poses(path: np.ndarray, waypoints: Any = None, default_count: int = 6) -> np.ndarray:
    """The configurations a static picture draws the arm at.

    ``waypoints``: ``None`` = the path's own rows when there are at most ``default_count``,
    else ``default_count`` poses evenly spaced along it; an int = that many evenly spaced
    poses; a sequence of ints = those rows of the path. Start and goal are always included.
    """
    if waypoints is None:
        if len(path) <= default_count:
            return path.copy()
        return resample(path, default_count)
    if isinstance(waypoints, (int, np.integer)) and not isinstance(waypoints, bool):
        if waypoints < 2:
            raise ValueError(f"waypoints: expected at least 2 poses, got {waypoints}")
        return resample(path, int(waypoints))
    try:
        idx = [int(i) for i in waypoints]
    except (TypeError, ValueError):
        raise ValueError("waypoints: expected None, an int or a sequence of row indices") from None
    n = len(path)
    for i in idx:
        if not -n <= i < n:
            raise ValueError(f"waypoints: index {i} out of range for a path of {n} rows")
    rows = sorted({i % n for i in idx} | {0, n - 1})
    return path[rows]


# ---- primitive meshes, in the primitive's own frame --------------------------------------

def box_mesh(size: Sequence[float]) -> Mesh:
    hx, hy, hz = (0.5 * float(s) for s in size)
    v = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    # vertex index = 4*ix + 2*iy + iz; faces wound counter-clockwise seen from outside.
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return v, faces


def cylinder_mesh(radius: float, length: float, segments: int = CYLINDER_SEGMENTS) -> Mesh:
    a = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    ring = np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)
    h = 0.5 * float(length)
    v = np.concatenate([np.c_[ring, np.full(segments, -h)], np.c_[ring, np.full(segments, h)]])
    faces: list[tuple[int, ...]] = [(i, (i + 1) % segments, segments + (i + 1) % segments, segments + i)
                                    for i in range(segments)]
    faces.append(tuple(range(segments - 1, -1, -1)))
    faces.append(tuple(range(segments, 2 * segments)))
    return v, faces


def sphere_mesh(radius: float, rings: int = SPHERE_RINGS, segments: int = SPHERE_SEGMENTS) -> Mesh:
    polar = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    az = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    pts = [[0.0, 0.0, -radius]]
    for p in polar:
        for t in az:
            pts.append([radius * np.sin(p) * np.cos(t), radius * np.sin(p) * np.sin(t), -radius * np.cos(p)])
    pts.append([0.0, 0.0, radius])
    v = np.array(pts)
    top = len(pts) - 1
    faces: list[tuple[int, ...]] = []
    for i in range(segments):
        faces.append((0, 1 + (i + 1) % segments, 1 + i))
    for r in range(rings - 2):
        b, c = 1 + r * segments, 1 + (r + 1) * segments
        for i in range(segments):
            j = (i + 1) % segments
            faces.append((b + i, b + j, c + j, c + i))
    last = 1 + (rings - 2) * segments
    for i in range(segments):
        faces.append((last + i, last + (i + 1) % segments, top))
    return v, faces


def shape_mesh(shape: dict[str, Any]) -> Mesh:
    """Mesh of one shape dict (a link shape, primitive or mesh, or an obstacle), in its own frame."""
    kind = shape.get("type")
    if kind == "box":
        return box_mesh(shape["size"])
    if kind == "cylinder":
        return cylinder_mesh(float(shape["radius"]), float(shape["length"]))
    if kind == "sphere":
        return sphere_mesh(float(shape["radius"]))
    if kind == "mesh":  # a robot's mesh link: its own triangles (winding as the file has it)
        return (np.asarray(shape["vertices"], dtype=float),
                [tuple(int(i) for i in t) for t in np.asarray(shape["triangles"])])
    raise ValueError(f"shape: unknown primitive type {kind!r}")


def quat_matrix(quat_xyzw: Sequence[float] | None) -> np.ndarray:
    if quat_xyzw is None:
        return np.eye(3)
    x, y, z, w = (float(c) for c in quat_xyzw)
    n = np.sqrt(x * x + y * y + z * z + w * w)
    if n == 0.0:
        return np.eye(3)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def obstacle_pose(ob: dict[str, Any]) -> np.ndarray:
    """4x4 world pose of an obstacle dict (centre + optional quaternion)."""
    pose = np.eye(4)
    pose[:3, :3] = quat_matrix(ob.get("quat_xyzw"))
    pose[:3, 3] = np.asarray(ob["center"], dtype=float)
    return pose


def transform(points: np.ndarray, pose: np.ndarray) -> np.ndarray:
    return points @ pose[:3, :3].T + pose[:3, 3]


def obstacles_of(scene: Any) -> list[dict[str, Any]]:
    if not hasattr(scene, "obstacles"):
        raise ValueError(f"scene: expected a simpnet.Scene, got {type(scene).__name__}")
    return list(scene.obstacles)


def is_furniture(ob: dict[str, Any]) -> bool:
    from simpnet.workspaces import FURNITURE

    return ob.get("name") in FURNITURE


def obstacle_meshes(scene: Any) -> list[tuple[dict[str, Any], Mesh]]:
    """Each obstacle with its mesh in world coordinates."""
    out = []
    for ob in obstacles_of(scene):
        v, f = shape_mesh(ob)
        out.append((ob, (transform(v, obstacle_pose(ob)), f)))
    return out


ARM_GEOMETRIES = ("primitives", "spheres")


def check_geometry(geometry: Any) -> str:
    """``geometry`` if it names a way to draw the arm (:data:`ARM_GEOMETRIES`), else ValueError."""
    if geometry not in ARM_GEOMETRIES:
        raise ValueError(f"geometry: expected one of {', '.join(ARM_GEOMETRIES)}, got {geometry!r}")
    return geometry


class ArmGeometry:
    """The robot as meshes in its link frames, posed by ``link_frames``: its link primitives
    (``geometry="primitives"``) or the collision spheres the "spheres" backend tests
    (``geometry="spheres"``, ``robot.collision_spheres``).

    Works for any robot the core loads: nothing here knows the UR5e. Links without shapes
    draw nothing.
    """

    def __init__(self, robot: Any, geometry: str = "primitives"):
        check_geometry(geometry)
        self.robot = robot
        self.link_names = list(robot.link_names)
        # (link index, mesh in link frame)
        self.parts: list[tuple[int, Mesh]] = []
        if geometry == "spheres":
            for li, link in enumerate(robot.collision_spheres):
                for centre, radius in zip(np.asarray(link["centers"], dtype=float).reshape(-1, 3),
                                          np.asarray(link["radii"], dtype=float)):
                    v, f = sphere_mesh(float(radius))
                    self.parts.append((li, (v + centre, f)))
            return
        for li, shapes in enumerate(robot.link_shapes):
            for shape in shapes:
                v, f = shape_mesh(shape)
                self.parts.append((li, (transform(v, np.asarray(shape["origin"], dtype=float)), f)))

    def frames(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(self.robot.link_frames(q), dtype=float)

    def meshes(self, q: np.ndarray) -> list[Mesh]:
        """Every link primitive as a world-frame mesh at configuration ``q``."""
        frames = self.frames(q)
        return [(transform(v, frames[li]), f) for li, (v, f) in self.parts]

    def polygons(self, q: np.ndarray) -> list[np.ndarray]:
        return [v[list(face)] for v, faces in self.meshes(q) for face in faces]


def mesh_polygons(meshes: Iterable[Mesh]) -> list[np.ndarray]:
    return [v[list(face)] for v, faces in meshes for face in faces]


def triangulate(faces: Sequence[Sequence[int]]) -> np.ndarray:
    """Fan triangulation of convex faces, (T, 3) int."""
    tris = [(face[0], face[i], face[i + 1]) for face in faces for i in range(1, len(face) - 1)]
    return np.asarray(tris, dtype=np.int32).reshape(-1, 3)


def shade(polygons: Sequence[np.ndarray], rgb: Sequence[float], alpha: float,
          light: Sequence[float] = (0.35, 0.45, 0.82), ambient: float = 0.45) -> np.ndarray:
    """(P, 4) RGBA per polygon: Lambert shading (two-sided) of a base colour."""
    light = np.asarray(light, dtype=float)
    light = light / np.linalg.norm(light)
    out = np.empty((len(polygons), 4))
    base = np.asarray(rgb, dtype=float)
    for i, poly in enumerate(polygons):
        n = np.cross(poly[1] - poly[0], poly[2] - poly[0])
        norm = np.linalg.norm(n)
        lam = abs(float(n @ light)) / norm if norm > 0 else 1.0
        out[i, :3] = np.clip(base * (ambient + (1.0 - ambient) * lam), 0.0, 1.0)
        out[i, 3] = alpha
    return out


def scene_bounds(scene: Any, points: np.ndarray | None = None, margin: float = 0.05) -> np.ndarray:
    """(2, 3) lower/upper corner around the obstacles and the given points."""
    parts = [v for _, (v, _) in obstacle_meshes(scene)]
    if points is not None and len(points):
        parts.append(np.asarray(points).reshape(-1, 3))
    if not parts:
        return np.array([[-1.0, -1.0, 0.0], [1.0, 1.0, 1.0]])
    allp = np.concatenate(parts)
    return np.stack([allp.min(axis=0) - margin, allp.max(axis=0) + margin])
