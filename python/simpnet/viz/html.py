"""A standalone HTML page of a scene and a path: inline data, inline JS, no network needed.

The page carries its data in ``<script type="application/json" id="simpnet-data">``: the scene
(``Scene.to_dict()``), the path, the link meshes in their link frames, the link poses of every
animation frame and the tool-point trace. A small hand-written canvas renderer (orbit with
the mouse, zoom with the wheel, a slider and a play button) draws it with flat-shaded,
depth-sorted polygons.
"""

from __future__ import annotations

import html as _html
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from simpnet._atomic import atomic_write_text
from simpnet.viz import _geometry as geo

HTML_FORMAT = "simpnet.viz.html"
HTML_VERSION = 1
MAX_FRAMES = 300


def _rgb255(rgb: tuple[float, float, float]) -> list[int]:
    return [int(round(255 * c)) for c in rgb]


def _round(a: np.ndarray, digits: int = 5) -> list:
    return np.round(np.asarray(a, dtype=float), digits).tolist()


def scene_data(scene: Any, path: Any, *, robot: Any = None, geometry: str = "primitives", title: str | None = None,
               max_frames: int = MAX_FRAMES) -> dict[str, Any]:
    """The JSON-ready data the HTML page draws (also handy for other front ends).

    Frames are the path densified to 0.05 rad, resampled to at most ``max_frames`` poses
    evenly spaced by joint-space distance; each frame holds one 3x4 row-major pose per link.
    """
    robot = geo.resolve_robot(robot)
    q = geo.as_path(path, robot.dof)
    arm = geo.ArmGeometry(robot, geometry)
    dense = geo.densify(q)
    if len(dense) > max_frames:
        dense = geo.resample(dense, max_frames)
    frames = [_round(arm.frames(c)[:, :3, :].reshape(len(arm.link_names), 12)) for c in dense]
    obstacles = []
    for ob, (v, f) in geo.obstacle_meshes(scene):
        obstacles.append({"name": ob.get("name"), "type": ob.get("type"),
                          "furniture": geo.is_furniture(ob),
                          "vertices": _round(v), "faces": [list(map(int, face)) for face in f]})
    links = [{"link": li, "vertices": _round(v), "faces": [list(map(int, face)) for face in f]}
             for li, (v, f) in arm.parts]
    to_dict = getattr(scene, "to_dict", None)
    scene_dict = to_dict() if callable(to_dict) else {"obstacles": geo.obstacles_of(scene)}
    return {
        "format": HTML_FORMAT, "version": HTML_VERSION,
        "title": title or f"SIMPNet: {robot.name}",
        "robot": {"name": robot.name, "dof": robot.dof, "joint_names": list(robot.joint_names),
                  "link_names": list(arm.link_names)},
        "scene": json.loads(json.dumps(scene_dict, default=_json_default)),
        "path": _round(q, 8),
        "mesh": {"obstacles": obstacles, "links": links},
        "frames": frames,
        "trace": _round(np.array([robot.ee_position(c) for c in dense])),
        "colors": {"arm": _rgb255(geo.ARM_RGB), "start": _rgb255(geo.START_RGB),
                   "goal": _rgb255(geo.GOAL_RGB), "trace": _rgb255(geo.TRACE_RGB),
                   "obstacle": _rgb255(geo.OBSTACLE_RGB), "furniture": _rgb255(geo.FURNITURE_RGB)},
    }


def _json_default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def export_html(scene: Any, path: Any, out_html: str | os.PathLike, *, robot: Any = None,
                geometry: str = "primitives",
                title: str | None = None) -> Path:
    """Write a standalone HTML page showing the scene and the arm moving along ``path``.

    The file opens offline in any browser (everything inline, no CDN). The arm is orange, the
    start and goal poses faint green and red ghosts, the tool-point trace purple. Drag to
    orbit, wheel to zoom, the slider or the play button (or the space bar) to move along the
    path. The data is in a ``<script type="application/json" id="simpnet-data">`` block
    (see :func:`scene_data`; ``data["scene"]`` is ``Scene.to_dict()``).

    Args:
        scene: a ``simpnet.Scene``.
        path: (N, dof) joint angles in radians (a single (dof,) pose is allowed).
        out_html: the file to write, ending in ``.html`` or ``.htm``; written atomically.
        robot: the ``simpnet.Robot`` (default: ``Robot.ur5e()``).
        title: the page title.

    Returns:
        The path of the written file.
    """
    out = geo.output_file(out_html, (".html", ".htm"), "out_html")
    data = scene_data(scene, path, robot=robot, geometry=geometry, title=title)
    # "</" cannot appear inside a <script> block; "<\/" is the same JSON string.
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    page = (_PAGE.replace("@@TITLE@@", _html.escape(data["title"]))
            .replace("@@DATA@@", payload).replace("@@SCRIPT@@", _SCRIPT))
    atomic_write_text(out, page)
    return out


def read_html_data(html_file: str | os.PathLike) -> dict[str, Any]:
    """The data block of a page written by :func:`export_html`."""
    text = Path(html_file).read_text(encoding="utf-8")
    start_tag = '<script type="application/json" id="simpnet-data">'
    i = text.find(start_tag)
    j = text.find("</script>", i)
    if i < 0 or j < 0:
        raise ValueError(f"html_file: no simpnet-data block in '{html_file}'")
    return json.loads(text[i + len(start_tag):j])


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>@@TITLE@@</title>
<style>
  html, body { margin: 0; height: 100%; background: #f5f5f3; font: 13px sans-serif; color: #222; }
  #view { display: block; width: 100%; height: calc(100% - 44px); cursor: grab; }
  #bar { height: 44px; display: flex; align-items: center; gap: 10px; padding: 0 12px;
         box-sizing: border-box; background: #e8e8e4; }
  #slider { flex: 1; }
  #title { position: absolute; top: 8px; left: 12px; font-weight: bold; }
  #hint { position: absolute; top: 8px; right: 12px; color: #666; }
</style>
</head>
<body>
<div id="title">@@TITLE@@</div>
<div id="hint">drag: orbit &middot; wheel: zoom &middot; space: play</div>
<canvas id="view"></canvas>
<div id="bar">
  <button id="play" type="button">&#9654; play</button>
  <input id="slider" type="range" min="0" max="0" value="0" step="1">
  <span id="label"></span>
</div>
<script type="application/json" id="simpnet-data">@@DATA@@</script>
<script>
@@SCRIPT@@
</script>
</body>
</html>
"""

_SCRIPT = r"""
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("simpnet-data").textContent);
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const slider = document.getElementById("slider");
  const label = document.getElementById("label");
  const playButton = document.getElementById("play");
  const frames = data.frames, nFrames = frames.length;
  slider.max = String(nFrames - 1);

  // Camera orbiting a target: azimuth/elevation in radians, z up.
  const bounds = (function () {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    const add = (p) => { for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); } };
    data.mesh.obstacles.forEach((o) => o.vertices.forEach(add));
    data.trace.forEach(add);
    frames[0].forEach((m) => add([m[3], m[7], m[11]]));
    if (!isFinite(lo[0])) { lo.splice(0, 3, -1, -1, 0); hi.splice(0, 3, 1, 1, 1); }
    return [lo, hi];
  })();
  const cam = {
    target: [0.5 * (bounds[0][0] + bounds[1][0]), 0.5 * (bounds[0][1] + bounds[1][1]), 0.35],
    az: 0.52, el: 0.45,
    dist: 1.05 * Math.hypot(bounds[1][0] - bounds[0][0], bounds[1][1] - bounds[0][1], bounds[1][2] - bounds[0][2]),
  };
  const light = norm([0.35, 0.45, 0.82]);

  function norm(v) { const n = Math.hypot(v[0], v[1], v[2]) || 1; return [v[0] / n, v[1] / n, v[2] / n]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function apply(m, p) {
    return [m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3],
            m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
            m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]];
  }

  // Polygons: {pts: world points, rgb, alpha, cull}. Obstacles are fixed; arms per frame.
  function meshPolys(vertices, faces, rgb, alpha, cull, out) {
    for (const f of faces) out.push({ pts: f.map((i) => vertices[i]), rgb: rgb, alpha: alpha, cull: cull });
  }
  const C = data.colors;
  const staticPolys = [];
  for (const o of data.mesh.obstacles)
    meshPolys(o.vertices, o.faces, o.furniture ? C.furniture : C.obstacle, o.furniture ? 0.35 : 0.45, false, staticPolys);
  function armPolys(frame, rgb, alpha, out) {
    for (const part of data.mesh.links) {
      const m = frame[part.link];
      meshPolys(part.vertices.map((p) => apply(m, p)), part.faces, rgb, alpha, true, out);
    }
  }
  const ghostPolys = [];
  if (nFrames > 1) {
    armPolys(frames[0], C.start, 0.22, ghostPolys);
    armPolys(frames[nFrames - 1], C.goal, 0.22, ghostPolys);
  }

  function draw(index) {
    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, w, h);
    const ce = Math.cos(cam.el), se = Math.sin(cam.el);
    const eye = [cam.target[0] + cam.dist * ce * Math.cos(cam.az), cam.target[1] + cam.dist * ce * Math.sin(cam.az),
                 cam.target[2] + cam.dist * se];
    const fwd = norm(sub(cam.target, eye));
    const right = norm(cross(fwd, [0, 0, 1]));
    const up = cross(right, fwd);
    const focal = 0.5 * Math.min(w, h) / Math.tan(0.38);
    const project = (p) => {
      const d = sub(p, eye);
      const z = Math.max(dot(d, fwd), 1e-3);
      return [0.5 * w + focal * dot(d, right) / z, 0.5 * h - focal * dot(d, up) / z, z];
    };
    const polys = staticPolys.concat(ghostPolys);
    armPolys(frames[index], C.arm, 1.0, polys);
    const items = [];
    for (const poly of polys) {
      const p = poly.pts;
      const n = norm(cross(sub(p[1], p[0]), sub(p[2], p[0])));
      const centre = [0, 0, 0];
      for (const q of p) { centre[0] += q[0] / p.length; centre[1] += q[1] / p.length; centre[2] += q[2] / p.length; }
      if (poly.cull && dot(n, sub(eye, centre)) <= 0) continue;
      const s = p.map(project);
      let depth = 0;
      for (const q of s) depth += q[2] / s.length;
      const shade = 0.45 + 0.55 * Math.abs(dot(n, light));
      items.push({ s: s, depth: depth, rgb: poly.rgb, alpha: poly.alpha, shade: shade, edge: !poly.cull });
    }
    items.sort((a, b) => b.depth - a.depth);
    ctx.lineJoin = "round";
    for (const it of items) {
      ctx.beginPath();
      ctx.moveTo(it.s[0][0], it.s[0][1]);
      for (let k = 1; k < it.s.length; k++) ctx.lineTo(it.s[k][0], it.s[k][1]);
      ctx.closePath();
      const r = Math.round(it.rgb[0] * it.shade), g = Math.round(it.rgb[1] * it.shade), b = Math.round(it.rgb[2] * it.shade);
      ctx.fillStyle = "rgba(" + r + "," + g + "," + b + "," + it.alpha + ")";
      ctx.fill();
      if (it.alpha >= 0.99) { ctx.strokeStyle = ctx.fillStyle; ctx.lineWidth = 0.6; ctx.stroke(); }
      else if (it.edge && it.s.length === 4) {
        ctx.strokeStyle = "rgba(" + Math.round(r * 0.6) + "," + Math.round(g * 0.6) + "," + Math.round(b * 0.6) + ",0.5)";
        ctx.lineWidth = 0.8; ctx.stroke();
      }
    }
    // Tool-point trace on top, as a guide.
    if (data.trace.length > 1) {
      ctx.beginPath();
      data.trace.forEach((p, k) => { const q = project(p); if (k === 0) ctx.moveTo(q[0], q[1]); else ctx.lineTo(q[0], q[1]); });
      ctx.strokeStyle = "rgb(" + C.trace.join(",") + ")"; ctx.lineWidth = 2; ctx.stroke();
    }
    label.textContent = "frame " + (index + 1) + " / " + nFrames;
  }

  let current = 0, playing = false, timer = null;
  function setFrame(i) { current = Math.max(0, Math.min(nFrames - 1, i)); slider.value = String(current); draw(current); }
  function setPlaying(on) {
    playing = on && nFrames > 1;
    playButton.innerHTML = playing ? "&#10074;&#10074; pause" : "&#9654; play";
    if (timer) { clearInterval(timer); timer = null; }
    if (playing) {
      if (current >= nFrames - 1) setFrame(0);
      timer = setInterval(() => { if (current >= nFrames - 1) setPlaying(false); else setFrame(current + 1); }, 40);
    }
  }
  slider.addEventListener("input", () => { setPlaying(false); setFrame(parseInt(slider.value, 10)); });
  playButton.addEventListener("click", () => setPlaying(!playing));
  window.addEventListener("keydown", (e) => { if (e.code === "Space") { e.preventDefault(); setPlaying(!playing); } });
  let drag = null;
  canvas.addEventListener("mousedown", (e) => { drag = [e.clientX, e.clientY]; });
  window.addEventListener("mouseup", () => { drag = null; });
  window.addEventListener("mousemove", (e) => {
    if (!drag) return;
    cam.az -= 0.01 * (e.clientX - drag[0]);
    cam.el = Math.max(-1.4, Math.min(1.4, cam.el + 0.01 * (e.clientY - drag[1])));
    drag = [e.clientX, e.clientY];
    draw(current);
  });
  canvas.addEventListener("wheel", (e) => { e.preventDefault(); cam.dist *= Math.exp(0.001 * e.deltaY); draw(current); }, { passive: false });
  window.addEventListener("resize", () => draw(current));
  setFrame(0);
})();
"""
