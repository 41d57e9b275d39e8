"""Static pictures with matplotlib's Agg canvas (no pyplot, so no global backend change)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from simpnet.viz import _geometry as geo

# Camera: in front of the arm (+x) and a little to its right, looking down at the table.
DEFAULT_VIEW = (28.0, 30.0)  # (elevation, azimuth) in degrees
_DPI = 100


def new_figure(size: tuple[float, float] = (7.0, 6.0)) -> Figure:
    """A Figure bound to an Agg canvas; nothing touches pyplot's global state."""
    fig = Figure(figsize=size, dpi=_DPI)
    FigureCanvasAgg(fig)
    return fig


def scene_polygons(scene: Any) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """Obstacle faces with translucent face colours and darker edge colours."""
    polys: list[np.ndarray] = []
    faces_rgba: list[np.ndarray] = []
    edges_rgba: list[np.ndarray] = []
    for ob, mesh in geo.obstacle_meshes(scene):
        furniture = geo.is_furniture(ob)
        rgb = geo.FURNITURE_RGB if furniture else geo.OBSTACLE_RGB
        p = geo.mesh_polygons([mesh])
        polys += p
        faces_rgba.append(geo.shade(p, rgb, 0.22 if furniture else 0.35))
        edge = np.array([*(np.asarray(rgb) * 0.6), 0.35 if furniture else 0.8])
        # Curved primitives: no edges on their many side faces, only on the outline.
        edges_rgba.append(np.tile(edge if ob.get("type") == "box" else [0, 0, 0, 0], (len(p), 1)))
    empty = np.zeros((0, 4))
    return (polys, np.concatenate(faces_rgba) if faces_rgba else empty,
            np.concatenate(edges_rgba) if edges_rgba else empty)


def arm_polygons(arm: geo.ArmGeometry, q: np.ndarray, rgb: Sequence[float], alpha: float
                 ) -> tuple[list[np.ndarray], np.ndarray]:
    polys = arm.polygons(q)
    return polys, geo.shade(polys, rgb, alpha)


def setup_axes(fig: Figure, bounds: np.ndarray, view: tuple[float, float] = DEFAULT_VIEW,
               zoom: float = 1.1):
    """3D axes filling the figure, with equal scale on x, y, z, z up."""
    ax = fig.add_axes((0.0, 0.0, 1.0, 0.94), projection="3d")
    lo, hi = bounds
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(np.maximum(hi - lo, 1e-3)), zoom=zoom)
    ax.view_init(elev=view[0], azim=view[1])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.tick_params(labelsize=7)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.pane.set_alpha(0.15)
    return ax


def plot_bounds(scene: Any, arm: geo.ArmGeometry, poses: np.ndarray) -> np.ndarray:
    pts = np.concatenate([np.concatenate([v for v, _ in arm.meshes(q)]) for q in poses])
    lo, hi = geo.scene_bounds(scene, pts)
    lo[2] = min(lo[2], 0.0)
    return np.stack([lo, hi])


def uniform_faces(polys: list) -> np.ma.MaskedArray:
    """Faces of 3 or more vertices as one (faces, most vertices, 3) array, each padded with its
    last vertex and the padding masked. Given a ragged list, matplotlib pads it itself with
    uninitialised memory, whose garbage can overflow its projection (a RuntimeWarning)."""
    most = max((len(f) for f in polys), default=3)
    data = np.zeros((len(polys), most, 3))
    mask = np.zeros(data.shape, dtype=bool)
    for i, face in enumerate(polys):
        face = np.asarray(face, dtype=float)
        data[i, :len(face)] = face
        data[i, len(face):] = face[-1]
        mask[i, len(face):] = True
    return np.ma.MaskedArray(data, mask=mask)


def plot_plan(scene: Any, path: Any, out_png: str | os.PathLike, *, robot: Any = None,
              geometry: str = "primitives",
              title: str | None = None, waypoints: Any = None,
              view: tuple[float, float] = DEFAULT_VIEW, size: tuple[float, float] = (7.0, 6.0)) -> Path:
    """Write a PNG of the scene with the arm drawn along ``path``.

    The obstacles are translucent (the table slabs, wall and other furniture in grey, the
    obstacles the planner sees in blue); the arm is drawn from its link primitives at the
    key poses chosen by ``waypoints`` (see below): the start pose solid green, the goal pose
    solid red, the poses between in translucent orange. The tool-point trace of the densified
    path is a purple line.

    Args:
        scene: a ``simpnet.Scene``.
        path: (N, dof) joint angles in radians, start first (a single (dof,) pose is allowed).
        out_png: the file to write, ending in ``.png``; its folder is created.
        robot: the ``simpnet.Robot`` (default: ``Robot.ur5e()``).
        geometry: draw the link primitives ("primitives") or the collision spheres ("spheres").
        title: text above the picture.
        waypoints: which poses to draw: ``None`` = the path's rows if there are at most 6,
            else 6 poses evenly spaced along it; an int = that many evenly spaced poses; a
            sequence of ints = those rows. Start and goal are always drawn.
        view: camera (elevation, azimuth) in degrees.
        size: figure size in inches (100 dpi).

    Returns:
        The path of the written PNG.
    """
    robot = geo.resolve_robot(robot)
    q = geo.as_path(path, robot.dof)
    out = geo.output_file(out_png, (".png",), "out_png")
    arm = geo.ArmGeometry(robot, geometry)
    poses = geo.key_poses(q, waypoints)
    dense = geo.densify(q)
    trace = np.array([robot.ee_position(c) for c in dense])

    fig = new_figure(size)
    ax = setup_axes(fig, plot_bounds(scene, arm, poses), view)
    polys, face_rgba, edge_rgba = scene_polygons(scene)
    polys, face_rgba, edge_rgba = list(polys), [face_rgba], [edge_rgba]
    for i, pose in enumerate(poses):
        if len(poses) > 1 and i == 0:
            rgb, alpha = geo.START_RGB, 1.0
        elif len(poses) > 1 and i == len(poses) - 1:
            rgb, alpha = geo.GOAL_RGB, 1.0
        else:
            rgb, alpha = geo.ARM_RGB, 1.0 if len(poses) == 1 else 0.3
        p, c = arm_polygons(arm, pose, rgb, alpha)
        polys += p
        face_rgba.append(c)
        edge_rgba.append(np.zeros((len(p), 4)))
    # One collection, so matplotlib depth-sorts arm and obstacle faces together.
    ax.add_collection3d(Poly3DCollection(uniform_faces(polys), facecolors=np.concatenate(face_rgba),
                                         edgecolors=np.concatenate(edge_rgba), linewidths=0.6))
    if len(trace) > 1:
        ax.plot(trace[:, 0], trace[:, 1], trace[:, 2], color=geo.TRACE_RGB, lw=2.0, zorder=10,
                label="tool-point trace")
        ax.scatter(*trace[0], color=geo.START_RGB, s=30, depthshade=False, zorder=11, label="start")
        ax.scatter(*trace[-1], color=geo.GOAL_RGB, s=30, depthshade=False, zorder=11, label="goal")
        ax.legend(loc="upper left", fontsize=8, frameon=False)
    if title:
        fig.suptitle(str(title), y=0.98)
    fig.savefig(out, dpi=_DPI)
    return out


def plot_trajectory(trajectory: Any, out_png: str | os.PathLike, *, joint_names: Any = None,
                    title: str | None = None, size: tuple[float, float] = (7.0, 7.5)) -> Path:
    """Write a PNG of a :class:`simpnet.trajectory.Trajectory`: positions, velocities and
    accelerations against time, one line per joint, the limits dashed where the trajectory
    knows them.

    Returns:
        The path of the written PNG.
    """
    for field in ("t", "q", "qd", "qdd"):
        if not hasattr(trajectory, field):
            raise ValueError(f"trajectory: expected a simpnet.trajectory.Trajectory, got {type(trajectory).__name__}")
    t = np.asarray(trajectory.t, dtype=float)
    dof = np.asarray(trajectory.q).shape[1]
    out = geo.output_file(out_png, (".png",), "out_png")
    names = list(joint_names) if joint_names is not None else [f"joint {j}" for j in range(dof)]
    fig = new_figure(size)
    rows = (("q", "position [rad]", None), ("qd", "velocity [rad/s]", "max_velocity"),
            ("qdd", "acceleration [rad/s²]", "max_acceleration"))
    for k, (field, label, limit) in enumerate(rows):
        ax = fig.add_subplot(3, 1, k + 1)
        values = np.asarray(getattr(trajectory, field), dtype=float)
        for j in range(dof):
            line, = ax.plot(t, values[:, j], lw=1.3, label=names[j] if j < len(names) else f"joint {j}")
            bound = np.asarray(getattr(trajectory, limit), dtype=float)[j] if limit else np.nan
            if np.isfinite(bound):
                ax.axhline(bound, color=line.get_color(), lw=0.7, ls="--")
                ax.axhline(-bound, color=line.get_color(), lw=0.7, ls="--")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=7, ncol=3, loc="best")
            if title:
                ax.set_title(str(title))
    ax.set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(out, dpi=_DPI)
    return out


def plot_joints(path: Any, out_png: str | os.PathLike, *, robot: Any = None,
                title: str | None = None, size: tuple[float, float] = (7.0, 3.6)) -> Path:
    """Write a PNG of the joint angles over the path, one line per joint.

    x is the cumulative joint-space distance (L2 over straight segments, radians), so the
    picture does not depend on how densely the path is sampled; dots mark the path's own
    waypoints. The joints are named from ``robot.joint_names`` (default robot: the UR5e).

    Returns:
        The path of the written PNG.
    """
    robot = geo.resolve_robot(robot)
    q = geo.as_path(path, robot.dof)
    out = geo.output_file(out_png, (".png",), "out_png")
    s = geo.cumulative_distance(q)
    fig = new_figure(size)
    ax = fig.add_subplot(111)
    names = list(robot.joint_names)
    for j in range(robot.dof):
        ax.plot(s, q[:, j], marker="o", ms=3, lw=1.5, label=names[j] if j < len(names) else f"joint {j}")
    ax.set_xlabel("joint-space distance along the path [rad]")
    ax.set_ylabel("joint angle [rad]")
    ax.axhline(np.pi, color="0.7", lw=0.8, ls="--")
    ax.axhline(-np.pi, color="0.7", lw=0.8, ls="--")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="best")
    if title:
        ax.set_title(str(title))
    fig.tight_layout()
    fig.savefig(out, dpi=_DPI)
    return out
