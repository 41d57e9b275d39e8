"""Scenes with JSON persistence (the obstacles themselves live in the C++ core)."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

from simpnet import _core
from simpnet._atomic import atomic_write_text, read_json

SCENE_FORMAT = "simpnet.scene"
SCENE_VERSION = 1
_MAX_OBSTACLES = 100_000


class Scene(_core.Scene):
    """Obstacles of a workspace: boxes, cylinders and spheres in the world frame.

    ``to_dict``/``from_dict`` and ``save``/``load`` give a versioned JSON form; ``save`` writes
    atomically (a temporary file, then a rename), so an interrupted save never leaves a
    half-written scene behind.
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
        scene = cls()
        for i, ob in enumerate(obstacles):
            where = f"data['obstacles'][{i}]"
            if not isinstance(ob, dict):
                raise ValueError(f"{where}: expected a dict, got {type(ob).__name__}")
            kind = ob.get("type")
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
                else:
                    raise ValueError(f"{where}['type']: expected 'box', 'cylinder' or 'sphere', got {kind!r}")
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
        return Scene.from_dict(self.to_dict())

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _core.Scene) and self.obstacles == other.obstacles

    __hash__ = None  # mutable

    def __repr__(self) -> str:
        kinds: dict[str, int] = {}
        for ob in self.obstacles:
            kinds[ob["type"]] = kinds.get(ob["type"], 0) + 1
        parts = ", ".join(f"{n} {k}{'es' if k == 'box' and n != 1 else 's' if n != 1 else ''}"
                          for k, n in kinds.items())
        return f"<simpnet.Scene {parts or 'empty'}>"


def _number(value: Any, where: str, key: str) -> float:
    try:
        number = float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else math.nan
    except OverflowError:  # an int beyond float range
        number = math.nan
    if not math.isfinite(number):
        raise ValueError(f"{where}['{key}']: expected a finite number, got {value!r}")
    return number
