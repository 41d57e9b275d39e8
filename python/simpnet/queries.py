"""Start/goal queries: sampling them in a workspace, the hard subset, and query sets on disk
(a scene with its queries, so every planner is evaluated on identical problems)."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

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
    trivially short (wrapped is the stricter test: the unwrapped length the planners travel and
    the cost counts is never shorter). Candidates are drawn in fixed batches, so the first k queries do not
    depend on ``n``.

    ``checker`` (default: a new ``CollisionChecker(robot, scene)``) must check ``robot`` in
    ``scene``. ``max_tries`` bounds the candidate configurations drawn (default
    ``20_000 + 5_000 * n``); ``RuntimeError`` when it runs out.
    """
    n = _count(n, "n")
    if max_tries is None:
        max_tries = 20_000 + 5_000 * n
    max_tries = _count(max_tries, "max_tries")
    stream = _QueryStream(robot, scene, seed, checker=checker, region=region,
                          min_separation=min_separation, joint_bounds=joint_bounds)
    return stream.take(n, max_tries)


class _QueryStream:
    """The seeded sequence of queries :func:`sample_queries` describes, drawn on demand: one
    stream's first n queries are sample_queries(n), the next ones continue it."""

    def __init__(self, robot: _core.Robot, scene: _core.Scene, seed: int, *,
                 checker: _core.CollisionChecker | None, region: Sequence[Sequence[float]],
                 min_separation: float, joint_bounds: tuple[Any, Any] | None) -> None:
        seed = _seed(seed)
        self.robot = robot
        self.checker = _core.CollisionChecker(robot, scene) if checker is None else checker
        self.box = _region(region)
        self.min_separation = _finite(min_separation, "min_separation")
        if self.min_separation < 0:
            raise ValueError(f"min_separation: expected >= 0, got {self.min_separation}")
        lower, upper = query_joint_bounds(robot) if joint_bounds is None else joint_bounds
        self.lower = np.asarray(lower, dtype=np.float64).reshape(-1)
        self.upper = np.asarray(upper, dtype=np.float64).reshape(-1)
        if self.lower.shape != (robot.dof,) or self.upper.shape != (robot.dof,):
            raise ValueError(f"joint_bounds: expected two ({robot.dof},) arrays (lower, upper)")
        if not (np.all(np.isfinite(self.lower)) and np.all(np.isfinite(self.upper))):
            raise ValueError("robot: expected finite planning bounds (robot.lower, robot.upper)")
        self.rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_QUERY_STREAM,)))
        self.drawn = 0  # candidate configurations drawn so far
        self.pending: np.ndarray | None = None  # a kept configuration waiting for its partner
        self.valid: list[np.ndarray] = []  # the current batch's valid candidates not yet used

    def take(self, n: int, max_tries: int) -> np.ndarray:
        """The next n queries; RuntimeError when more than ``max_tries`` candidates (counted
        from the stream's start) would be needed."""
        robot = self.robot
        queries = np.empty((n, 2, robot.dof))
        found = 0
        while found < n:
            if not self.valid:
                if self.drawn >= max_tries:
                    raise RuntimeError(f"sample_queries: found {found} of {n} queries in {self.drawn} "
                                       f"candidate configurations (max_tries={max_tries}); the region "
                                       "may be unreachable or blocked in this scene")
                batch = self.rng.uniform(self.lower, self.upper, size=(_QUERY_BATCH, robot.dof))
                self.drawn += _QUERY_BATCH
                self.valid = list(batch[np.asarray(self.checker.is_valid_batch(batch), dtype=bool)][::-1])
                continue
            q = self.valid.pop()
            p = robot.ee_position(q)
            if not all(lo <= v <= hi for v, (lo, hi) in zip(p, self.box)):
                continue
            if self.pending is None:
                self.pending = q
                continue
            if np.linalg.norm(_wrap(q - self.pending)) >= self.min_separation:
                queries[found, 0], queries[found, 1] = self.pending, q
                found += 1
            self.pending = None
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


def sample_with_hard(robot: _core.Robot, scene: _core.Scene, n: int, min_hard: int, seed: int, *,
                     checker: _core.CollisionChecker | None = None, resolution: float = 0.05,
                     max_queries: int | None = None,
                     accept: Callable[[np.ndarray, np.ndarray], bool] | None = None,
                     **sample_options: Any) -> tuple[np.ndarray, np.ndarray, int]:
    """``(queries, hard, n_all)``: the first ``n_all = n`` queries are :func:`sample_queries`'s
    first ``n`` (the uniform sample, the "all" subset); after them come the hard queries (see
    :func:`is_hard` at ``resolution``) among the ones the same stream draws next, until at least
    ``min_hard`` of all are hard (none are added when the first ``n`` hold enough). So the hard
    subset has ``max(min_hard, hard among the first n)`` queries, drawn from the same
    distribution, and the first ``n`` do not depend on ``min_hard``.

    ``accept(start, goal)``, when given, is asked about every hard query the stream draws (an
    easy one is solved by its direct segment): one it rejects is dropped, and the stream's next
    query takes its place, in the uniform sample as among the added hard ones. So the uniform
    sample is then a uniform sample of the accepted queries (the suites' solvability rule,
    :class:`simpnet.eval.suites.SolvableRule`).

    ``max_queries`` (default ``max(50 * n, 50 * min_hard)``) caps the queries drawn in all
    (rejected ones included); ``RuntimeError`` saying how many hard ones were found when it is
    reached. ``sample_options`` go to :func:`sample_queries`.
    """
    n = _count(n, "n")
    if isinstance(min_hard, bool) or not isinstance(min_hard, int) or min_hard < 0:
        raise ValueError(f"min_hard: expected an int >= 0, got {min_hard!r}")
    if max_queries is None:
        max_queries = 50 * max(n, min_hard)
    max_queries = _count(max_queries, "max_queries")
    if max_queries < n:
        raise ValueError(f"max_queries: expected >= n ({n}), got {max_queries}")
    if checker is None:
        checker = _core.CollisionChecker(robot, scene)
    max_tries = sample_options.pop("max_tries", None)
    max_tries = _count(20_000 + 5_000 * max_queries if max_tries is None else max_tries, "max_tries")
    stream = _QueryStream(robot, scene, seed, checker=checker,
                          region=sample_options.pop("region", QUERY_REGION),
                          min_separation=sample_options.pop("min_separation", 0.5),
                          joint_bounds=sample_options.pop("joint_bounds", None))
    if sample_options:
        raise ValueError(f"sample_options: not options of sample_queries: {sorted(sample_options)}")
    drawn = 0

    def take(k: int) -> tuple[np.ndarray, np.ndarray]:
        """The stream's next k queries and their hard mask, rejected hard ones dropped."""
        nonlocal drawn
        chunk = stream.take(k, max_tries)
        drawn += k
        chunk_hard = hard_mask(checker, chunk, resolution)
        if accept is not None:
            kept = np.array([not h or bool(accept(s, g)) for (s, g), h in zip(chunk, chunk_hard)], dtype=bool)
            chunk, chunk_hard = chunk[kept], chunk_hard[kept]
        return chunk, chunk_hard

    def cap_reached(what: str) -> RuntimeError:
        return RuntimeError(f"sample_with_hard: {what} in {drawn} queries (max_queries={max_queries}); "
                            "raise max_queries or lower min_hard")

    queries, hard = take(n)
    while len(queries) < n:  # rejected queries: the next ones take their places
        if drawn >= max_queries:
            raise cap_reached(f"{len(queries)} of the n={n} accepted queries found")
        more, more_hard = take(min(n - len(queries), max_queries - drawn))
        queries, hard = np.concatenate([queries, more]), np.concatenate([hard, more_hard])
    extra = []
    found = int(hard.sum())
    while found < min_hard:
        if drawn >= max_queries:
            raise cap_reached(f"{found} of the min_hard={min_hard} hard queries found")
        chunk, chunk_hard = take(min(256, max_queries - drawn))
        keep = chunk[chunk_hard][:min_hard - found]
        extra.append(keep)
        found += len(keep)
    if extra:
        queries = np.concatenate([queries, *extra])
        hard = np.concatenate([hard, np.ones(len(queries) - n, dtype=bool)])
    return queries, hard, n


@dataclass(eq=False)
class QuerySet:
    """One evaluated workspace and its fixed queries, with a versioned JSON form.

    ``queries`` is (n, 2, dof) start/goal pairs; ``hard`` is (n,) bool, True where the direct
    segment collides at ``resolution``. ``seed`` is the workspace seed (``None`` for an
    explicit layout), ``query_seed`` the seed of :func:`sample_queries`. ``n_all``: None when
    every query is the uniform sample; else only the first ``n_all`` are (the "all" subset) and
    the rest are hard queries drawn after them to fill the hard subset
    (:func:`sample_with_hard`). ``save`` writes atomically; floats survive the round trip
    exactly. ``meta`` holds free-form JSON values.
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
    n_all: int | None = None

    @property
    def in_all(self) -> np.ndarray:
        """(n,) bool: which queries belong to the uniform sample (the "all" subset)."""
        n = len(self.queries) if self.n_all is None else self.n_all
        return np.arange(len(self.queries)) < n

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
            **({} if self.n_all is None else {"n_all": int(self.n_all)}),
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
        n_all = data.get("n_all")
        if n_all is not None:
            if isinstance(n_all, bool) or not isinstance(n_all, int) or not 0 <= n_all <= len(queries):
                raise ValueError(f"data['n_all']: expected null or an int in [0, {len(queries)}], got {n_all!r}")
            if not all(hard_list[n_all:]):
                raise ValueError("data['hard']: the queries after the first n_all must all be hard "
                                 "(they were added to fill the hard subset)")
        return cls(family=family, seed=seed, scene=scene, queries=queries,
                   hard=np.asarray(hard_list, dtype=bool).reshape(len(hard_list)),
                   robot=robot, query_seed=query_seed, resolution=resolution,
                   n_objects=n_objects, meta=meta, n_all=n_all)

    def save(self, path: str | os.PathLike) -> None:
        """Write the query set as JSON, atomically."""
        text = json.dumps(self.to_dict(), allow_nan=False, separators=(",", ":")) + "\n"
        atomic_write_text(Path(path), text)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "QuerySet":
        """Read a file written by :meth:`save`; ``ValueError`` naming the bad field."""
        return cls.from_dict(read_json(Path(path), "query set", "path"))
