"""Scenes with JSON persistence. There is one Scene type, the core's ``_core.Scene`` (what a
CollisionChecker holds and returns): this module gives it its JSON methods and Python manners."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from simpnet import _core
from simpnet._atomic import atomic_write_text, read_json

SCENE_FORMAT = "simpnet.scene"
SCENE_VERSION = 1
_MAX_OBSTACLES = 100_000


#: The keys an obstacle of each type may have in the JSON form (anything else is an error: a
#: typo such as "quat" must not silently give an axis-aligned box).
_KEYS = {"box": {"type", "name", "center", "size", "quat_xyzw"},
         "cylinder": {"type", "name", "center", "radius", "length", "quat_xyzw"},
         "sphere": {"type", "name", "center", "radius"},
         "mesh": {"type", "name", "center", "quat_xyzw", "vertices", "triangles"}}


class _SceneJson:
    """Obstacles of a workspace: boxes, cylinders, spheres and triangle meshes in the world frame.

    A mesh obstacle's JSON form holds its triangles inline (``vertices`` [[x, y, z], ...] in the
    mesh frame, ``triangles`` [[i, j, k], ...], with ``center`` and ``quat_xyzw``), so a saved
    scene needs no mesh file; files written before meshes existed load unchanged.

    ``to_dict``/``from_dict`` and ``save``/``load`` give a versioned JSON form; ``save`` writes
    atomically (a temporary file, then a rename), so an interrupted save never leaves a
    half-written scene behind. (The methods of ``simpnet.Scene``; see the end of this module.)
    """

    def to_dict(self) -> dict[str, Any]:
        return {"format": SCENE_FORMAT, "version": SCENE_VERSION, "obstacles": self.obstacles}

    @classmethod
    def from_dict(cls, data: Any) -> "Scene":
        if not isinstance(data, dict):
            raise ValueError(f"data: expected a dict with 'obstacles', got {type(data).__name__}")
        if data.get("format", SCENE_FORMAT) != SCENE_FORMAT:
            raise ValueError(f"data: expected format {SCENE_FORMAT!r}, got {data.get('format')!r}")
        version = data.get("version", SCENE_VERSION)
        if version != SCENE_VERSION:
            raise ValueError(f"data: unsupported scene version {version!r} (expected {SCENE_VERSION})")
        obstacles = data.get("obstacles")
        if not isinstance(obstacles, list):
            raise ValueError("data['obstacles']: expected a list of obstacle dicts")
        if len(obstacles) > _MAX_OBSTACLES:
            raise ValueError(f"data['obstacles']: expected at most {_MAX_OBSTACLES} obstacles")
        unknown = set(data) - {"format", "version", "obstacles"}
        if unknown:
            raise ValueError(f"data: unknown keys {sorted(unknown)} (expected format, version, obstacles)")
        scene = cls()
        for i, ob in enumerate(obstacles):
            where = f"data['obstacles'][{i}]"
            if not isinstance(ob, dict):
                raise ValueError(f"{where}: expected a dict, got {type(ob).__name__}")
            kind = ob.get("type")
            extra = set(ob) - _KEYS.get(kind, set(ob))
            if extra:
                raise ValueError(f"{where}: unknown keys {sorted(map(str, extra))} for a {kind} "
                                 f"(expected {', '.join(sorted(_KEYS[kind]))})")
            for key in ("center", "size", "quat_xyzw", "vertices"):
                if _has_bool(ob.get(key)):
                    raise ValueError(f"{where}['{key}']: expected numbers, got {repr(ob[key])[:80]}")
            name = ob.get("name")
            if name is not None and not isinstance(name, str):
                raise ValueError(f"{where}['name']: expected a string")
            try:
                if kind == "box":
                    scene.add_box(ob["center"], ob["size"], ob.get("quat_xyzw"), name)
                elif kind == "cylinder":
                    scene.add_cylinder(ob["center"], _number(ob["radius"], where, "radius"),
                                       _number(ob["length"], where, "length"),
                                       ob.get("quat_xyzw"), name)
                elif kind == "sphere":
                    scene.add_sphere(ob["center"], _number(ob["radius"], where, "radius"), name)
                elif kind == "mesh":
                    scene.add_mesh(ob["vertices"], ob["triangles"], ob["center"], ob.get("quat_xyzw"), name)
                else:
                    raise ValueError(f"{where}['type']: expected 'box', 'cylinder', 'sphere' or 'mesh', "
                                     f"got {kind!r}")
            except KeyError as missing:
                raise ValueError(f"{where}: missing key {missing}") from None
            except (ValueError, TypeError) as err:
                if str(err).startswith(where):
                    raise
                raise ValueError(f"{where}: {err}") from None
        return scene

    def save(self, path: str | os.PathLike) -> None:
        atomic_write_text(Path(path), json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Scene":
        return cls.from_dict(read_json(Path(path), "scene", "path"))

    def copy(self) -> "Scene":
        return _core.Scene.from_dict(self.to_dict())

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _core.Scene) and self.obstacles == other.obstacles

    def __repr__(self) -> str:
        kinds: dict[str, int] = {}
        for ob in self.obstacles:
            kinds[ob["type"]] = kinds.get(ob["type"], 0) + 1
        parts = ", ".join(f"{n} {k}{'es' if k in ('box', 'mesh') and n != 1 else 's' if n != 1 else ''}"
                          for k, n in kinds.items())
        return f"<simpnet.Scene {parts or 'empty'}>"


def box_rows(scene: Any, skip: Any = frozenset(), argument: str = "scene", hint: str = "") -> Any:
    """(n, 6) rows ``[cx, cy, cz, L, W, H]`` of the obstacles of ``scene`` whose names are not in
    ``skip``, in scene order: what a sampling network reads. Each must be an axis-aligned box
    (the only shape the networks read); anything else is a ValueError naming ``argument`` and
    the obstacle, with ``hint`` appended, never a silent omission."""
    if not isinstance(scene, _core.Scene):
        raise ValueError(f"{argument}: expected a simpnet.Scene, got {type(scene).__name__}")
    rows = []
    for i, ob in enumerate(scene.obstacles):
        if ob.get("name") in skip:
            continue
        quat = ob.get("quat_xyzw", [0.0, 0.0, 0.0, 1.0])
        if ob["type"] != "box" or not np.allclose(np.abs(quat), [0.0, 0.0, 0.0, 1.0]):
            kind = "rotated box" if ob["type"] == "box" else ob["type"]
            raise ValueError(f"{argument}: obstacle {i} ({ob.get('name')!r}) is a {kind}, but the "
                             f"network reads axis-aligned boxes only{hint}")
        rows.append(list(ob["center"]) + list(ob["size"]))
    return np.asarray(rows, dtype=np.float64).reshape(len(rows), 6)


def _has_bool(value: Any) -> bool:
    """True for a bool anywhere in a (nested) list: JSON true must not load as 1 m."""
    if isinstance(value, bool):
        return True
    return isinstance(value, (list, tuple)) and any(_has_bool(v) for v in value)


def _number(value: Any, where: str, key: str) -> float:
    try:
        number = float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else math.nan
    except OverflowError:  # an int beyond float range
        number = math.nan
    if not math.isfinite(number):
        raise ValueError(f"{where}['{key}']: expected a finite number, got {value!r}")
    return number


# One Scene type: the JSON methods go onto the core's class itself, so a scene read back from a
# CollisionChecker (checker.scene) is the same type, with the same methods, as simpnet.Scene().
for _name in ("to_dict", "save", "copy", "__eq__", "__repr__"):
    setattr(_core.Scene, _name, _SceneJson.__dict__[_name])
_core.Scene.from_dict = classmethod(_SceneJson.from_dict.__func__)
_core.Scene.load = classmethod(_SceneJson.load.__func__)
_core.Scene.__hash__ = None  # mutable
_core.Scene.__doc__ = _SceneJson.__doc__
Scene = _core.Scene
