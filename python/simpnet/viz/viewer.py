"""Interactive 3D viewer in the browser, with viser (the optional extra ``simpnet[viz]``).

The robot is drawn from its link primitives (the same meshes as the static pictures, so any
URDF the core loads works, offline); the scene boxes are translucent; the path plays back with
a slider and a play button. The server binds to 127.0.0.1 unless told otherwise.
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np

from simpnet.viz import _geometry as geo

MAX_FRAMES = 600


def _require_viser() -> Any:
    try:
        import viser
    except ImportError:
        raise ImportError("the 3D viewer needs viser: pip install 'simpnet[viz]'") from None
    return viser


def _rgb255(rgb: tuple[float, float, float]) -> tuple[int, int, int]:
    return tuple(int(round(255 * c)) for c in rgb)  # type: ignore[return-value]


def _wxyz(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a 3x3 rotation matrix (Shepperd's method)."""
    m = rotation
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    q = np.asarray(q)
    return q / np.linalg.norm(q)


class PlanViewer:
    """A scene, an arm and a path on a ``viser.ViserServer``, with playback controls.

    Made by :func:`build_viewer`. ``set_frame(i)`` poses the arm at frame ``i`` (thread-safe:
    the GUI callbacks and the playback thread call it too); ``close()`` stops the playback
    thread (the server itself belongs to the caller).
    """

    def __init__(self, server: Any, scene: Any, path: np.ndarray, robot: Any, fps: float,
                 geometry: str = "primitives"):
        self.server = server
        self.robot = robot
        self.path = path
        self.fps = float(fps)
        self._arm = geo.ArmGeometry(robot, geometry)
        dense = geo.densify(path)
        self.frames = geo.resample(dense, MAX_FRAMES) if len(dense) > MAX_FRAMES else dense
        self._lock = threading.RLock()  # set_frame may re-enter through the slider callback
        self._stop = threading.Event()
        self.playing = False
        self.current = 0
        self._build_scene(scene)
        self._build_gui()
        self.set_frame(0)
        self._thread = threading.Thread(target=self._playback, name="simpnet-viewer-playback", daemon=True)
        self._thread.start()

    @property
    def n_frames(self) -> int:
        return len(self.frames)

    def _build_scene(self, scene: Any) -> None:
        s = self.server.scene
        s.set_up_direction("+z")
        for i, (ob, (v, f)) in enumerate(geo.obstacle_meshes(scene)):
            furniture = geo.is_furniture(ob)
            name = ob.get("name") or f"obstacle_{i}"
            s.add_mesh_simple(f"/scene/{i:03d}_{_node_name(name)}", vertices=v.astype(np.float32),
                              faces=geo.triangulate(f), flat_shading=True, side="double",
                              color=_rgb255(geo.FURNITURE_RGB if furniture else geo.OBSTACLE_RGB),
                              opacity=0.45 if furniture else 0.6, cast_shadow=False, receive_shadow=False)
        ghosts = (("start", self.path[0], geo.START_RGB), ("goal", self.path[-1], geo.GOAL_RGB))
        for label, q, rgb in ghosts if len(self.path) > 1 else ():
            for k, (v, f) in enumerate(self._arm.meshes(q)):
                s.add_mesh_simple(f"/ghosts/{label}/part_{k:02d}", vertices=v.astype(np.float32),
                                  faces=geo.triangulate(f), color=_rgb255(rgb), opacity=0.3,
                                  flat_shading=True, cast_shadow=False, receive_shadow=False)
        trace = np.array([self.robot.ee_position(q) for q in self.frames], dtype=np.float32)
        if len(trace) > 1:
            s.add_line_segments("/trace", points=np.stack([trace[:-1], trace[1:]], axis=1),
                                colors=_rgb255(geo.TRACE_RGB), thickness=0.006)
        self._link_nodes = []
        parts_by_link: dict[int, list[geo.Mesh]] = {}
        for li, mesh in self._arm.parts:
            parts_by_link.setdefault(li, []).append(mesh)
        for li, name in enumerate(self._arm.link_names):
            node = s.add_frame(f"/robot/{li:02d}_{_node_name(name)}", show_axes=False)
            for k, (v, f) in enumerate(parts_by_link.get(li, [])):
                s.add_mesh_simple(f"/robot/{li:02d}_{_node_name(name)}/part_{k:02d}",
                                  vertices=v.astype(np.float32), faces=geo.triangulate(f),
                                  color=_rgb255(geo.ARM_RGB), flat_shading=True)
            self._link_nodes.append(node)
        lo, hi = geo.scene_bounds(scene, trace)
        centre = 0.5 * (lo + hi)
        self.server.initial_camera.look_at = (float(centre[0]), float(centre[1]), 0.3)
        self.server.initial_camera.position = (float(centre[0]) + 2.4, float(centre[1]) + 1.5, 1.6)

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.add_markdown(f"**{self.robot.name}**: {len(self.path)} waypoints, "
                         f"length {geo.cumulative_distance(self.path)[-1]:.2f} rad")
        self.slider = gui.add_slider("frame", min=0, max=max(self.n_frames - 1, 1), step=1, initial_value=0,
                                     disabled=self.n_frames < 2)
        self.play_button = gui.add_button("Play", disabled=self.n_frames < 2)
        self.loop_box = gui.add_checkbox("Loop", initial_value=False)
        self.speed = gui.add_slider("fps", min=1, max=60, step=1, initial_value=int(round(self.fps)))

        @self.slider.on_update
        def _(_: Any) -> None:
            if int(self.slider.value) != self.current:
                self.set_frame(int(self.slider.value))

        @self.play_button.on_click
        def _(_: Any) -> None:
            self.set_playing(not self.playing)

    def set_playing(self, on: bool) -> None:
        self.playing = bool(on) and self.n_frames > 1
        if self.playing and self.current >= self.n_frames - 1:
            self.set_frame(0)
        self.play_button.label = "Pause" if self.playing else "Play"

    def set_frame(self, index: int) -> None:
        """Pose the arm at frame ``index`` (clipped to the frames)."""
        with self._lock:
            index = int(np.clip(index, 0, self.n_frames - 1))
            self.current = index
            frames = self._arm.frames(self.frames[index])
            with self.server.atomic():
                for node, pose in zip(self._link_nodes, frames):
                    node.wxyz = _wxyz(pose[:3, :3])
                    node.position = pose[:3, 3]
            if int(self.slider.value) != index:
                self.slider.value = index

    def _playback(self) -> None:
        while not self._stop.is_set():
            if self.playing:
                nxt = self.current + 1
                if nxt >= self.n_frames:
                    if self.loop_box.value:
                        nxt = 0
                    else:
                        self.set_playing(False)
                        nxt = self.current
                self.set_frame(nxt)
            self._stop.wait(1.0 / max(1.0, float(self.speed.value)))

    def close(self) -> None:
        """Stop the playback thread (idempotent)."""
        self._stop.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)


def _node_name(name: str) -> str:
    return "".join(c if c.isalnum() or c in "_-" else "_" for c in str(name)) or "node"


def build_viewer(server: Any, scene: Any, path: Any = None, *, robot: Any = None, fps: float = 25.0,
                 geometry: str = "primitives") -> PlanViewer:
    """Put the scene, the arm and the path's playback controls on a running viser server.

    Args:
        server: a ``viser.ViserServer``.
        scene: a ``simpnet.Scene``.
        path: (N, dof) joint angles (a single pose allowed; ``None`` = the zero configuration).
        robot: the ``simpnet.Robot`` (default: ``Robot.ur5e()``).
        fps: the initial playback speed, frames per second (frames are 0.05 rad apart).
        geometry: draw the link primitives ("primitives") or the collision spheres ("spheres").

    Returns:
        The :class:`PlanViewer`; call ``close()`` on it before stopping the server.
    """
    robot = geo.resolve_robot(robot)
    q = np.zeros((1, robot.dof)) if path is None else geo.as_path(path, robot.dof)
    if not 1.0 <= float(fps) <= 60.0:
        raise ValueError(f"fps: expected 1..60, got {fps!r}")
    geo.obstacles_of(scene)
    return PlanViewer(server, scene, q, robot, fps, geometry)


def serve(scene: Any, path: Any = None, *, robot: Any = None, host: str = "127.0.0.1", port: int = 8080,
          fps: float = 25.0, block: bool = True, geometry: str = "primitives") -> PlanViewer:
    """Serve the interactive viewer at ``http://host:port`` (viser).

    Binds to 127.0.0.1 by default, so only this machine can connect; pass ``host="0.0.0.0"``
    to share it on the network; ``port=0`` picks a free port (``viewer.server.get_port()``).
    With ``block=True`` (the default) it runs until Ctrl-C and
    then stops the server; with ``block=False`` it returns the :class:`PlanViewer` at once
    (stop it with ``viewer.close(); viewer.server.stop()``).
    """
    viser = _require_viser()
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise ValueError(f"port: expected an int in 0..65535, got {port!r}")
    server = viser.ViserServer(host=host, port=port, verbose=block)  # viser prints the URL
    try:
        viewer = build_viewer(server, scene, path, robot=robot, fps=fps, geometry=geometry)
    except BaseException:
        server.stop()
        raise
    if not block:
        return viewer
    try:
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        viewer.close()
        server.stop()
    return viewer
