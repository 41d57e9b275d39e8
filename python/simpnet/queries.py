"""Start/goal queries: sampling them in a workspace, the hard subset, and query sets on disk
(a scene with its queries, so every planner is evaluated on identical problems)."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from simpnet import _core
from simpnet._atomic import atomic_write_text, check_header, read_json
from simpnet._validate import (_count, _family, _finite, _float_array, _region, _seed, _wrap)
from simpnet.layout_facts import _n_objects, is_seen
from simpnet.scene import Scene

#: Where a query's tool point must lie: ((x_lo, x_hi), (y_lo, y_hi), (z_lo, z_hi)) in m.
QUERY_REGION = ((0.1, 1.0), (-1.0, 1.0), (0.1, 1.0))
QUERY_SET_FORMAT = "simpnet.query_set"
QUERY_SET_VERSION = 1
_QUERY_STREAM = 1
_QUERY_BATCH = 1024  # fixed, so sample_queries(n) is a prefix of sample_queries(m > n)


#: Where query configurations of the UR5e are drawn: its planning bounds, with shoulder_lift
#: limited to [-pi, 0] (upper arm at or above the horizontal). With bounds of [-pi, pi], the
#: states with shoulder_lift in (pi/2, pi] (upper arm tilted below the +x horizontal) form a
#: C-space component of their own: reaching the rest means passing +-pi, which the bounds
#: forbid, or swinging the upper arm down through the table. Queries with one end there have no
#: solution at all (measured: every RRTConnect timeout on seen workspaces had shoulder_lift >
#: 2.8), so they are not drawn.
UR5E_QUERY_SHOULDER_LIFT = (-math.pi, 0.0)


def query_joint_bounds(robot: _core.Robot) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) joint box that :func:`sample_queries` draws from by default: the robot's
    planning bounds, and for the UR5e :data:`UR5E_QUERY_SHOULDER_LIFT` on shoulder_lift_joint."""
    lower = np.array(robot.lower, dtype=np.float64)
    upper = np.array(robot.upper, dtype=np.float64)
    if robot.name == "ur5e" and "shoulder_lift_joint" in robot.joint_names:
        j = robot.joint_names.index("shoulder_lift_joint")
        lower[j] = max(lower[j], UR5E_QUERY_SHOULDER_LIFT[0])
        upper[j] = min(upper[j], UR5E_QUERY_SHOULDER_LIFT[1])
    return lower, upper


def sample_queries(robot: _core.Robot, scene: _core.Scene, n: int, seed: int, *,
                   checker: _core.CollisionChecker | None = None,
                   region: Sequence[Sequence[float]] = QUERY_REGION,
                   min_separation: float = 0.5,
                   joint_bounds: tuple[Any, Any] | None = None,
                   max_tries: int | None = None) -> np.ndarray:
    """(n, 2, dof) start/goal pairs for ``robot`` in ``scene``; reproducible from ``seed``.

    Each configuration is drawn uniformly in ``joint_bounds`` (default
    :func:`query_joint_bounds`: the planning bounds, shoulder_lift <= 0 on the UR5e)
    and kept when ``checker.is_valid`` holds and its tool point (``robot.ee_position``, the tip
    link's origin) lies in ``region`` (default :data:`QUERY_REGION`). Consecutive kept
    configurations form a pair (start, goal); a pair is dropped when the wrapped joint-space
    distance between them is below ``min_separation`` (default 0.5 rad), so no query is
    trivially short. Candidates are drawn in fixed batches, so the first k queries do not
    depend on ``n``.

    ``checker`` (default: a new ``CollisionChecker(robot, scene)``) must check ``robot`` in
    ``scene``. ``max_tries`` bounds the candidate configurations drawn (default
    ``20_000 + 5_000 * n``); ``RuntimeError`` when it runs out.
    """
    n = _count(n, "n")
    seed = _seed(seed)
    if checker is None:
        checker = _core.CollisionChecker(robot, scene)
    box = _region(region)
    min_separation = _finite(min_separation, "min_separation")
    if min_separation < 0:
        raise ValueError(f"min_separation: expected >= 0, got {min_separation}")
    if max_tries is None:
        max_tries = 20_000 + 5_000 * n
    max_tries = _count(max_tries, "max_tries")

    lower, upper = query_joint_bounds(robot) if joint_bounds is None else joint_bounds
    lower = np.asarray(lower, dtype=np.float64).reshape(-1)
    upper = np.asarray(upper, dtype=np.float64).reshape(-1)
    if lower.shape != (robot.dof,) or upper.shape != (robot.dof,):
        raise ValueError(f"joint_bounds: expected two ({robot.dof},) arrays (lower, upper)")
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        raise ValueError("robot: expected finite planning bounds (robot.lower, robot.upper)")
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_QUERY_STREAM,)))
    queries = np.empty((n, 2, robot.dof))
    found = 0
    pending = None  # a kept configuration waiting for its partner
    drawn = 0
    while found < n:
        if drawn >= max_tries:
            raise RuntimeError(f"sample_queries: found {found} of {n} queries in {drawn} "
                               f"candidate configurations (max_tries={max_tries}); the region "
                               "may be unreachable or blocked in this scene")
        batch = rng.uniform(lower, upper, size=(_QUERY_BATCH, robot.dof))
        drawn += _QUERY_BATCH
        for q in batch[np.asarray(checker.is_valid_batch(batch), dtype=bool)]:
            p = robot.ee_position(q)
            if not all(lo <= v <= hi for v, (lo, hi) in zip(p, box)):
                continue
            if pending is None:
                pending = q
                continue
            if np.linalg.norm(_wrap(q - pending)) >= min_separation:
                queries[found, 0], queries[found, 1] = pending, q
                found += 1
                if found == n:
                    break
            pending = None
    return queries


def is_hard(checker: _core.CollisionChecker, start: Any, goal: Any, resolution: float = 0.05) -> bool:
    """True when the direct segment start -> goal collides at ``resolution`` (rad)."""
    return not checker.check_motion(start, goal, resolution)


def hard_mask(checker: _core.CollisionChecker, queries: Any, resolution: float = 0.05) -> np.ndarray:
    """(n,) bool: which of the (n, 2, dof) ``queries`` are hard (see :func:`is_hard`)."""
    queries = np.asarray(queries, dtype=np.float64)
    if queries.ndim != 3 or queries.shape[1] != 2:
        raise ValueError(f"queries: expected shape (n, 2, dof), got {queries.shape}")
    return np.fromiter((is_hard(checker, s, g, resolution) for s, g in queries),
                       dtype=bool, count=len(queries))


@dataclass(eq=False)
class QuerySet:
    """One evaluated workspace and its fixed queries, with a versioned JSON form.

    ``queries`` is (n, 2, dof) start/goal pairs; ``hard`` is (n,) bool, True where the direct
    segment collides at ``resolution``. ``seed`` is the workspace seed (``None`` for an
    explicit layout), ``query_seed`` the seed of :func:`sample_queries`. ``save`` writes
    atomically; floats survive the round trip exactly. ``meta`` holds free-form JSON values.
    """

    family: str
    seed: int | None
    scene: Scene
    queries: np.ndarray
    hard: np.ndarray
    robot: str
    query_seed: int
    resolution: float = 0.05
    n_objects: int | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def dof(self) -> int:
        return int(self.queries.shape[2])

    @property
    def seen(self) -> bool:
        return self.seed is not None and is_seen(self.seed)

    def __len__(self) -> int:
        return len(self.queries)

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": QUERY_SET_FORMAT,
            "version": QUERY_SET_VERSION,
            "family": self.family,
            "seed": self.seed,
            "n_objects": self.n_objects,
            "robot": self.robot,
            "dof": self.dof,
            "query_seed": self.query_seed,
            "resolution": self.resolution,
            "scene": self.scene.to_dict(),
            "queries": np.asarray(self.queries, dtype=np.float64).tolist(),
            "hard": [bool(h) for h in self.hard],
            "meta": self.meta,
        }

    @classmethod
    def from_dict(cls, data: Any) -> "QuerySet":
        data = check_header(data, QUERY_SET_FORMAT, QUERY_SET_VERSION)
        for key in ("family", "seed", "robot", "dof", "query_seed", "resolution", "scene",
                    "queries", "hard"):
            if key not in data:
                raise ValueError(f"data['{key}']: missing")
        family = _family(data["family"], "data['family']")
        seed = None if data["seed"] is None else _seed(data["seed"], "data['seed']")
        n_objects = data.get("n_objects")
        if n_objects is not None:
            n_objects = _n_objects(family, n_objects, "data['n_objects']")
        robot = data["robot"]
        if not isinstance(robot, str) or not robot:
            raise ValueError(f"data['robot']: expected a robot name, got {robot!r}")
        dof = data["dof"]
        if isinstance(dof, bool) or not isinstance(dof, int) or dof < 1:
            raise ValueError(f"data['dof']: expected a positive int, got {dof!r}")
        query_seed = _seed(data["query_seed"], "data['query_seed']")
        resolution = _finite(data["resolution"], "data['resolution']")
        if resolution <= 0:
            raise ValueError(f"data['resolution']: expected > 0, got {resolution}")
        scene = Scene.from_dict(data["scene"])
        queries = _float_array(data["queries"], "data['queries']", (None, 2, dof))
        hard_list = data["hard"]
        if not isinstance(hard_list, list) or not all(isinstance(h, bool) for h in hard_list):
            raise ValueError("data['hard']: expected a list of booleans")
        if len(hard_list) != len(queries):
            raise ValueError(f"data['hard']: expected {len(queries)} entries (one per query), "
                             f"got {len(hard_list)}")
        meta = data.get("meta", {})
        if not isinstance(meta, dict):
            raise ValueError(f"data['meta']: expected a dict, got {type(meta).__name__}")
        return cls(family=family, seed=seed, scene=scene, queries=queries,
                   hard=np.asarray(hard_list, dtype=bool).reshape(len(hard_list)),
                   robot=robot, query_seed=query_seed, resolution=resolution,
                   n_objects=n_objects, meta=meta)

    def save(self, path: str | os.PathLike) -> None:
        """Write the query set as JSON, atomically."""
        text = json.dumps(self.to_dict(), allow_nan=False, separators=(",", ":")) + "\n"
        atomic_write_text(Path(path), text)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "QuerySet":
        """Read a file written by :meth:`save`; ``ValueError`` naming the bad field."""
        return cls.from_dict(read_json(Path(path), "query set", "path"))
