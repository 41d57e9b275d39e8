"""Pictures, animations, a standalone HTML page and an interactive viewer of plans.

Everything draws the robot from its link primitives (``Robot.link_shapes`` posed by
``Robot.link_frames``), so any URDF the core loads works. The arm is orange, the start pose
green, the goal pose red, the tool-point trace purple, the obstacles blue and the furniture
(table slabs, wall) grey.

- :func:`plot_trajectory`: a PNG of a timed trajectory (positions, velocities, accelerations).
- :func:`plot_plan` / :func:`plot_joints`: PNGs with matplotlib's Agg canvas (pyplot and the
  global backend are left alone).
- :func:`animate_plan`: a GIF (Pillow) or MP4 (ffmpeg on PATH) of the motion.
- :func:`export_html`: one self-contained HTML file (inline data and renderer, opens offline).
- :func:`serve`: the viser viewer with a playback slider (``pip install 'simpnet[viz]'``),
  on 127.0.0.1 by default.
- :func:`show`: one entry point for the command line, choosing by the output's suffix.
- :func:`load_path`: read a path from a CSV or from ``simpnet plan`` / ``simpnet demo`` JSON.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from simpnet.viz.animation import animate_plan
from simpnet.viz.html import export_html, read_html_data, scene_data
from simpnet.viz.static import plot_joints, plot_plan, plot_trajectory

__all__ = [
    "animate_plan",
    "build_viewer",
    "export_html",
    "load_path",
    "plot_joints",
    "plot_trajectory",
    "plot_plan",
    "read_html_data",
    "scene_data",
    "serve",
    "show",
]

SHOW_SUFFIXES = (".png", ".gif", ".mp4", ".html", ".htm")


def serve(scene: Any, path: Any = None, *, robot: Any = None, host: str = "127.0.0.1", port: int = 8080,
          fps: float = 25.0, block: bool = True, geometry: str = "primitives") -> Any:
    """Serve the interactive viser viewer; see :func:`simpnet.viz.viewer.serve`."""
    from simpnet.viz import viewer

    return viewer.serve(scene, path, robot=robot, host=host, port=port, fps=fps, block=block, geometry=geometry)


def build_viewer(server: Any, scene: Any, path: Any = None, *, robot: Any = None, fps: float = 25.0,
                 geometry: str = "primitives") -> Any:
    """Build the viewer on a running viser server; see :func:`simpnet.viz.viewer.build_viewer`."""
    from simpnet.viz import viewer

    return viewer.build_viewer(server, scene, path, robot=robot, fps=fps, geometry=geometry)


def show(scene: Any, path: Any = None, output: str | os.PathLike | None = None, *, robot: Any = None,
         title: str | None = None, host: str = "127.0.0.1", port: int = 8080,
         geometry: str = "primitives") -> Path | None:
    """Show a scene and a path: write ``output``, or serve the viewer when it is ``None``.

    By ``output``'s suffix: ``.png`` -> :func:`plot_plan`, ``.gif``/``.mp4`` ->
    :func:`animate_plan`, ``.html``/``.htm`` -> :func:`export_html`. With ``output=None`` it
    runs :func:`serve` until Ctrl-C (needs viser). ``path=None`` shows the arm at the zero
    configuration. ``geometry``: draw the link primitives ("primitives") or the collision
    spheres the "spheres" backend tests ("spheres").

    Returns:
        The written file, or ``None`` after the viewer stopped.
    """
    from simpnet.viz import _geometry as geo

    robot = geo.resolve_robot(robot)
    geo.check_geometry(geometry)  # before anything is served or written
    q = np.zeros((1, robot.dof)) if path is None else geo.as_path(path, robot.dof)
    if output is None:
        serve(scene, q, robot=robot, host=host, port=port, geometry=geometry)
        return None
    suffix = Path(output).suffix.lower() if isinstance(output, (str, os.PathLike)) else ""
    if suffix == ".png":
        return plot_plan(scene, q, output, robot=robot, title=title, geometry=geometry)
    if suffix in (".gif", ".mp4"):
        return animate_plan(scene, q, output, robot=robot, title=title, geometry=geometry)
    if suffix in (".html", ".htm"):
        return export_html(scene, q, output, robot=robot, title=title, geometry=geometry)
    raise ValueError(f"output: expected a file ending in {', '.join(SHOW_SUFFIXES)} or None, got {output!r}")


def load_path(file: str | os.PathLike, planner: str | None = None) -> np.ndarray:
    """Read an (N, dof) path from a file.

    Accepted: a CSV (one configuration per row, ``#`` comment header allowed, as
    ``simpnet plan --output x.csv`` writes), a JSON object with ``"path"`` (``simpnet plan
    --output x.json``), or a ``demo.json`` with ``"plans"`` (``planner`` picks one; by default
    the first plan that has a non-empty path).
    """
    file = Path(file)
    if not file.is_file():
        raise FileNotFoundError(f"file: no path file at '{file}'")
    if file.suffix.lower() == ".csv":
        try:
            arr = np.loadtxt(file, delimiter=",", ndmin=2)
        except ValueError as err:
            raise ValueError(f"file: '{file}' is not a CSV of joint angles ({err})") from None
    else:
        try:
            data = json.loads(file.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise ValueError(f"file: '{file}' is not valid JSON ({err})") from None
        if not isinstance(data, dict):
            raise ValueError(f"file: expected a JSON object with 'path' or 'plans' in '{file}'")
        if "plans" in data and isinstance(data["plans"], dict):
            plans = data["plans"]
            if planner is not None:
                if planner not in plans:
                    raise ValueError(f"planner: {planner!r} not in '{file}' (has {', '.join(plans)})")
                chosen = plans[planner]
            else:
                chosen = next((p for p in plans.values() if isinstance(p, dict) and p.get("path")), None)
                if chosen is None:
                    raise ValueError(f"file: no plan with a path in '{file}'")
            data = chosen
        if not isinstance(data, dict) or "path" not in data:
            raise ValueError(f"file: expected a 'path' entry in '{file}'")
        arr = np.asarray(data["path"], dtype=float)
    if arr.ndim != 2 or arr.shape[0] < 1 or not np.all(np.isfinite(arr)):
        raise ValueError(f"file: expected a finite (N, dof) path in '{file}', got shape {arr.shape}")
    return arr
