"""The motion along a path as a GIF (Pillow, always there with matplotlib) or an MP4 (ffmpeg)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.animation import FFMpegWriter, PillowWriter
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from simpnet.viz import _geometry as geo
from simpnet.viz import static


def animate_plan(scene: Any, path: Any, out_gif_or_mp4: str | os.PathLike, *, robot: Any = None,
                 geometry: str = "primitives",
                 fps: int = 12, frames: int | None = None, title: str | None = None,
                 view: tuple[float, float] = static.DEFAULT_VIEW,
                 size: tuple[float, float] = (5.0, 4.5)) -> Path:
    """Write an animation of the arm moving along ``path`` through the scene.

    The arm (orange) moves along the path densified to 0.05 rad and resampled to ``frames``
    frames evenly spaced by joint-space distance (default: 2 frames per 0.1 rad, between 12
    and 60); the start pose is a faint green ghost, the tool-point trace a purple line.

    Args:
        scene: a ``simpnet.Scene``.
        path: (N, dof) joint angles in radians.
        out_gif_or_mp4: the file to write; ``.gif`` uses Pillow, ``.mp4`` needs ``ffmpeg``
            on PATH (``RuntimeError`` otherwise).
        robot: the ``simpnet.Robot`` (default: ``Robot.ur5e()``).
        fps: frames per second, 1..60.
        frames: number of frames, 2..600 (default from the path length, see above).
        title: text above the picture.
        view: camera (elevation, azimuth) in degrees.
        size: figure size in inches (100 dpi).

    Returns:
        The path of the written file.
    """
    robot = geo.resolve_robot(robot)
    q = geo.as_path(path, robot.dof)
    out = geo.output_file(out_gif_or_mp4, (".gif", ".mp4"), "out_gif_or_mp4")
    if isinstance(fps, bool) or not isinstance(fps, (int, np.integer)) or not 1 <= fps <= 60:
        raise ValueError(f"fps: expected an int in 1..60, got {fps!r}")
    dense = geo.densify(q)
    if frames is None:
        frames = int(np.clip(round(20.0 * geo.cumulative_distance(dense)[-1]), 12, 60))
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or not 2 <= frames <= 600:
        raise ValueError(f"frames: expected an int in 2..600, got {frames!r}")
    if out.suffix.lower() == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise RuntimeError("out_gif_or_mp4: writing .mp4 needs ffmpeg on PATH; write a .gif instead")
        writer: Any = FFMpegWriter(fps=fps)
    else:
        writer = PillowWriter(fps=fps)

    arm = geo.ArmGeometry(robot, geometry)
    poses = geo.resample(dense, int(frames))
    trace = np.array([robot.ee_position(c) for c in dense])
    fig = static.new_figure(size)
    ax = static.setup_axes(fig, static.plot_bounds(scene, arm, geo.resample(dense, 8)), view, zoom=1.35)
    ax.set_axis_off()  # the ticks and panes cost three quarters of each frame's drawing time
    if title:
        fig.suptitle(str(title), y=0.98)
    scene_polys, scene_faces, scene_edges = static.scene_polygons(scene)
    ghost, ghost_faces = static.arm_polygons(arm, q[0], geo.START_RGB, 0.15)
    if len(trace) > 1:
        ax.plot(trace[:, 0], trace[:, 1], trace[:, 2], color=geo.TRACE_RGB, lw=1.5, zorder=10)
    collection = None

    def draw(pose: np.ndarray) -> Any:
        moving, moving_faces = static.arm_polygons(arm, pose, geo.ARM_RGB, 1.0)
        n_arm = len(ghost) + len(moving)
        drawn = Poly3DCollection(
            scene_polys + ghost + moving,
            facecolors=np.concatenate([scene_faces, ghost_faces, moving_faces]),
            edgecolors=np.concatenate([scene_edges, np.zeros((n_arm, 4))]), linewidths=0.6)
        ax.add_collection3d(drawn)
        return drawn

    # setup/finish by hand rather than writer.saving(): when a frame fails, saving() calls
    # finish(), which hides the real error behind an IndexError on zero frames.
    writer.setup(fig, str(out), dpi=static._DPI)
    try:
        # mplot3d's projection now and then overflows in a dot product while drawing a frame
        # (seen intermittently on identical input); the frame still renders: no warning.
        with np.errstate(over="ignore", invalid="ignore"):
            for pose in poses:
                if collection is not None:
                    collection.remove()
                collection = draw(pose)
                writer.grab_frame()
    except BaseException:
        proc = getattr(writer, "_proc", None)  # FFMpegWriter's encoder process
        if proc is not None:
            proc.kill()
        raise
    writer.finish()
    return out
