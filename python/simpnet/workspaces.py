"""The paper's workspaces (SPEC section 2): seeded layouts, start/goal queries, query sets on disk.

Two families share a table and four table objects placed at random:

* ``"simple"``: two desk slabs (``table_left`` at y = +0.6, ``table_right`` at y = -0.6; the arm
  looks along +x) and the ``monitor``, ``desktop``, ``screwdriver_box`` and ``container``,
  resting on the table (centre z = H/2).
* ``"complex"``: the same plus three fixed raised boxes (``desktop_1``, ``desktop_2``,
  ``container_2``) and a ``wall`` behind the robot.

The table slabs and the wall are *furniture*: always present, never shown to the network.
:func:`network_boxes` returns the other boxes, the ones a sampling network reads.

Every layout comes from a seed. Seeds ``0..9`` (:data:`SEEN_SEEDS`) are the ten training
("seen") workspaces of each family; any other seed gives an "unseen" workspace with the same
obstacle count. The same seed gives the same table-object placement in both families. Layouts
and queries draw from numpy ``Generator`` streams (PCG64 via :class:`numpy.random.SeedSequence`),
whose output numpy keeps stable across platforms and versions, so a seed names one workspace.

Evaluation should run on identical problems every time: build a :class:`QuerySet` once
(:func:`make_query_set`), ``save`` it, and ``load`` it for every planner.
"""

from __future__ import annotations

import json
import math
import numbers
import os
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from simpnet import _core
from simpnet._atomic import atomic_write_text, check_header, read_json
from simpnet.scene import Scene

__all__ = [
    "FAMILIES",
    "FURNITURE",
    "PAPER_UNSEEN_LAYOUT",
    "QUERY_REGION",
    "QUERY_SET_FORMAT",
    "QUERY_SET_VERSION",
    "RAISED_BOXES",
    "SEEN_SEEDS",
    "TABLE_OBJECTS",
    "LayoutRules",
    "QuerySet",
    "generate",
    "generate_layout",
    "hard_mask",
    "is_hard",
    "is_seen",
    "make_query_set",
    "network_boxes",
    "query_joint_bounds",
    "sample_queries",
    "table_positions",
    "unseen_seeds",
]

FAMILIES = ("simple", "complex")

#: The ten training ("seen") workspaces of each family are the layouts of seeds 0..9.
SEEN_SEEDS = tuple(range(10))

#: Table slabs: name, centre, full extents (m).
TABLE_SLABS = (
    ("table_left", (0.0, 0.6, -0.075), (2.0, 1.2, 0.1)),
    ("table_right", (0.0, -0.6, -0.075), (2.0, 1.2, 0.1)),
)

#: The four table objects, in placement order: name, full extents (L, W, H) in m.
TABLE_OBJECTS = (
    ("monitor", (0.30, 0.17, 0.10)),
    ("desktop", (0.28, 0.28, 0.18)),
    ("screwdriver_box", (0.28, 0.17, 0.24)),
    ("container", (0.30, 0.17, 0.10)),
)

#: The complex family's fixed raised boxes, in the order ``n_objects`` adds them.
RAISED_BOXES = (
    ("desktop_1", (0.15, -0.45, 0.55), (0.28, 0.28, 0.18)),
    ("desktop_2", (0.15, 0.55, 0.55), (0.28, 0.28, 0.18)),
    ("container_2", (0.0, 0.0, 0.8), (0.30, 0.17, 0.10)),
)

WALL = ("wall", (-0.8, 0.0, 0.4), (0.5, 2.4, 1.0))

#: Obstacle names that are furniture: present in every scene of the family, hidden from the network.
FURNITURE = frozenset({"table_left", "table_right", "wall"})

#: The unseen layout the authors used (table-object centres, x and y in m).
PAPER_UNSEEN_LAYOUT: Mapping[str, tuple[float, float]] = MappingProxyType({
    "monitor": (0.6, 0.6),
    "desktop": (0.25, -0.7),
    "screwdriver_box": (0.25, 0.6),
    "container": (0.4, 0.0),
})

#: Where a query's tool point must lie: ((x_lo, x_hi), (y_lo, y_hi), (z_lo, z_hi)) in m.
QUERY_REGION = ((0.1, 1.0), (-1.0, 1.0), (0.1, 1.0))

QUERY_SET_FORMAT = "simpnet.query_set"
QUERY_SET_VERSION = 1

# Stream tags: layouts and queries of one seed draw from independent streams.
_LAYOUT_STREAM = 0
_QUERY_STREAM = 1
_MAX_LAYOUT_ATTEMPTS = 1000
_TRIES_PER_OBJECT = 200
_QUERY_BATCH = 1024  # fixed, so sample_queries(n) is a prefix of sample_queries(m > n)
_N_TABLE = len(TABLE_OBJECTS)
_SIZES = dict(TABLE_OBJECTS)


@dataclass(frozen=True)
class LayoutRules:
    """Where table objects may go (SPEC section 2 defaults); all lengths in m.

    An object's centre lies in ``x_range`` x ``y_range`` and at least ``min_base_distance``
    from the base (the z axis); the footprints of any two objects are at least ``clearance``
    apart (Euclidean distance between the axis-aligned rectangles). With the defaults every
    footprint stays at least 0.10 m from the base axis (0.3 m minus the desktop's
    half-diagonal, 0.198 m), clear of the UR5e's base.
    """

    x_range: tuple[float, float] = (0.2, 0.8)
    y_range: tuple[float, float] = (-0.8, 0.8)
    min_base_distance: float = 0.3
    clearance: float = 0.02

    def __post_init__(self) -> None:
        for name in ("x_range", "y_range"):
            lo, hi = _pair(getattr(self, name), name)
            if not lo <= hi:
                raise ValueError(f"{name}: expected lo <= hi, got ({lo}, {hi})")
            object.__setattr__(self, name, (lo, hi))
        for name in ("min_base_distance", "clearance"):
            value = _finite(getattr(self, name), name)
            if value < 0:
                raise ValueError(f"{name}: expected >= 0, got {value}")
            object.__setattr__(self, name, value)


def is_seen(seed: int) -> bool:
    """True when ``seed`` is one of the ten training workspaces (:data:`SEEN_SEEDS`)."""
    return _seed(seed) in SEEN_SEEDS


def unseen_seeds(n: int, start: int = 1000) -> tuple[int, ...]:
    """``n`` consecutive seeds from ``start`` (default 1000), none of them seen."""
    n = _count(n, "n")
    start = _seed(start, "start")
    if start <= SEEN_SEEDS[-1]:
        raise ValueError(f"start: expected a seed above the seen seeds (> {SEEN_SEEDS[-1]}), got {start}")
    return tuple(range(start, start + n))


def generate(family: str, seed: int, n_objects: int | None = None, *,
             rules: LayoutRules | None = None) -> Scene:
    """The workspace of ``family`` (``"simple"`` or ``"complex"``) for ``seed``; reproducible.

    The four table objects are placed by rejection sampling under ``rules`` (default
    :class:`LayoutRules`). ``n_objects`` counts the obstacles the network sees (the furniture,
    table slabs and wall, is always present and never counted):

    * simple: only 4 (the default), the four table objects;
    * complex: 4..7, default 7: 4 = the four table objects, 5, 6, 7 add the raised boxes in
      the order ``desktop_1``, ``desktop_2``, ``container_2``. This is how we read the paper's
      Table III (the complex-trained model on workspaces with 4, 5, 6 and 7 obstacles).

    Obstacle order: table slabs, table objects, raised boxes, wall (names in module docs).
    Raises ``ValueError`` naming ``family``, ``seed`` or ``n_objects`` for bad values.
    """
    family = _family(family)
    n_objects = _n_objects(family, n_objects)
    seed = _seed(seed)
    rules = LayoutRules() if rules is None else rules
    if not isinstance(rules, LayoutRules):
        raise ValueError(f"rules: expected a LayoutRules, got {type(rules).__name__}")
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(_LAYOUT_STREAM,)))
    positions = _sample_layout(rng, rules, seed)
    return _build(family, positions, n_objects)


def generate_layout(family: str, positions: Mapping[str, Sequence[float]] | Sequence[Sequence[float]],
                    n_objects: int | None = None) -> Scene:
    """A workspace with the table objects at explicit ``positions`` (x, y of the centres).

    ``positions`` maps each of the four names in :data:`TABLE_OBJECTS` to (x, y), or is a
    (4, 2) array in that order, e.g. :data:`PAPER_UNSEEN_LAYOUT`. The sampling rules are not
    enforced (explicit layouts may lie anywhere), but footprints may not overlap.
    ``n_objects`` as in :func:`generate`.
    """
    family = _family(family)
    n_objects = _n_objects(family, n_objects)
    xy = _positions(positions)
    for i in range(_N_TABLE):
        for j in range(i):
            if _footprint_gap(xy[i], TABLE_OBJECTS[i][1], xy[j], TABLE_OBJECTS[j][1]) <= 0:
                raise ValueError(f"positions: footprints of {TABLE_OBJECTS[i][0]!r} and "
                                 f"{TABLE_OBJECTS[j][0]!r} overlap")
    return _build(family, xy, n_objects)


def table_positions(scene: _core.Scene) -> dict[str, tuple[float, float]]:
    """The (x, y) centres of the table objects found in ``scene``, by name."""
    out = {}
    for ob in _obstacles(scene):
        if ob.get("name") in _SIZES:
            out[ob["name"]] = (float(ob["center"][0]), float(ob["center"][1]))
    return out


def network_boxes(scene: _core.Scene) -> np.ndarray:
    """(n, 6) rows ``[cx, cy, cz, L, W, H]`` of the boxes the network sees, in scene order.

    That is every obstacle except the furniture (names in :data:`FURNITURE`: the table slabs
    and the wall). Each of them must be an axis-aligned box, the only shape the network reads;
    anything else raises ``ValueError``.
    """
    rows = []
    for i, ob in enumerate(_obstacles(scene)):
        if ob.get("name") in FURNITURE:
            continue
        if ob.get("type") != "box":
            raise ValueError(f"scene: obstacle {i} ({ob.get('name')!r}) is a {ob.get('type')}, "
                             "but the network reads only boxes")
        quat = ob.get("quat_xyzw", [0.0, 0.0, 0.0, 1.0])
        if not np.allclose(np.abs(quat), [0.0, 0.0, 0.0, 1.0]):
            raise ValueError(f"scene: box {i} ({ob.get('name')!r}) is rotated, "
                             "but the network reads only axis-aligned boxes")
        rows.append(list(ob["center"]) + list(ob["size"]))
    return np.asarray(rows, dtype=np.float64).reshape(len(rows), 6)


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


def make_query_set(robot: _core.Robot, family: str, seed: int, n: int = 200, *,
                   n_objects: int | None = None, query_seed: int | None = None,
                   resolution: float = 0.05, **sample_options: Any) -> QuerySet:
    """Generate workspace ``(family, seed, n_objects)`` and ``n`` queries in it (default 200).

    ``query_seed`` defaults to ``seed`` (the query stream is independent of the layout stream);
    ``sample_options`` go to :func:`sample_queries`.
    """
    scene = generate(family, seed, n_objects)
    query_seed = seed if query_seed is None else query_seed
    checker = _core.CollisionChecker(robot, scene)
    queries = sample_queries(robot, scene, n, query_seed, checker=checker, **sample_options)
    return QuerySet(family=_family(family), seed=_seed(seed), scene=scene, queries=queries,
                    hard=hard_mask(checker, queries, resolution), robot=robot.name,
                    query_seed=_seed(query_seed, "query_seed"), resolution=float(resolution),
                    n_objects=n_objects)


# -- internals ---------------------------------------------------------------------------------

def _sample_layout(rng: np.random.Generator, rules: LayoutRules, seed: int) -> np.ndarray:
    (x_lo, x_hi), (y_lo, y_hi) = rules.x_range, rules.y_range
    for _ in range(_MAX_LAYOUT_ATTEMPTS):
        xy = np.empty((_N_TABLE, 2))
        placed = 0
        for _ in range(_TRIES_PER_OBJECT):
            x, y = rng.uniform(x_lo, x_hi), rng.uniform(y_lo, y_hi)
            if math.hypot(x, y) < rules.min_base_distance:
                continue
            size = TABLE_OBJECTS[placed][1]
            if all(_footprint_gap((x, y), size, xy[j], TABLE_OBJECTS[j][1]) >= rules.clearance
                   for j in range(placed)):
                xy[placed] = (x, y)
                placed += 1
                if placed == _N_TABLE:
                    return xy
    raise RuntimeError(f"generate: no layout for seed {seed} satisfies {rules} "
                       f"in {_MAX_LAYOUT_ATTEMPTS} attempts")


def _footprint_gap(c0: Sequence[float], s0: Sequence[float], c1: Sequence[float],
                   s1: Sequence[float]) -> float:
    """Distance between two axis-aligned footprints; <= 0 when they touch or overlap."""
    gx = abs(c0[0] - c1[0]) - (s0[0] + s1[0]) / 2
    gy = abs(c0[1] - c1[1]) - (s0[1] + s1[1]) / 2
    if gx <= 0 and gy <= 0:
        return max(gx, gy)
    return math.hypot(max(gx, 0.0), max(gy, 0.0))


def _build(family: str, xy: np.ndarray, n_objects: int) -> Scene:
    scene = Scene()
    for name, center, size in TABLE_SLABS:
        scene.add_box(center, size, None, name)
    for (name, size), (x, y) in zip(TABLE_OBJECTS, xy):
        scene.add_box([float(x), float(y), size[2] / 2], size, None, name)
    if family == "complex":
        for name, center, size in RAISED_BOXES[: n_objects - _N_TABLE]:
            scene.add_box(center, size, None, name)
        scene.add_box(WALL[1], WALL[2], None, WALL[0])
    return scene


def _obstacles(scene: Any) -> list[dict[str, Any]]:
    if not isinstance(scene, _core.Scene):
        raise ValueError(f"scene: expected a simpnet.Scene, got {type(scene).__name__}")
    return scene.obstacles


def _wrap(delta: np.ndarray) -> np.ndarray:
    return (delta + np.pi) % (2 * np.pi) - np.pi


def _family(family: Any, name: str = "family") -> str:
    if family not in FAMILIES or not isinstance(family, str):
        raise ValueError(f"{name}: expected one of {FAMILIES}, got {family!r}")
    return family


def _n_objects(family: str, n_objects: Any, name: str = "n_objects") -> int:
    allowed = range(_N_TABLE, _N_TABLE + (len(RAISED_BOXES) if family == "complex" else 0) + 1)
    if n_objects is None:
        return allowed[-1]
    if isinstance(n_objects, bool) or not isinstance(n_objects, numbers.Integral) \
            or int(n_objects) not in allowed:
        raise ValueError(f"{name}: expected an int in {allowed[0]}..{allowed[-1]} for the "
                         f"{family} family, got {n_objects!r}")
    return int(n_objects)


def _seed(seed: Any, name: str = "seed") -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"{name}: expected a non-negative int, got {seed!r}")
    return int(seed)


def _count(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise ValueError(f"{name}: expected a non-negative int, got {value!r}")
    return int(value)


def _finite(value: Any, name: str) -> float:
    try:
        finite = not isinstance(value, bool) and isinstance(value, numbers.Real) and math.isfinite(value)
    except OverflowError:  # an int beyond float range
        finite = False
    if not finite:
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return float(value)


def _pair(value: Any, name: str) -> tuple[float, float]:
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected (lo, hi), got {value!r}") from None
    return _finite(lo, name), _finite(hi, name)


def _region(region: Any) -> tuple[tuple[float, float], ...]:
    try:
        axes = list(region)
    except TypeError:
        raise ValueError(f"region: expected ((x_lo, x_hi), (y_lo, y_hi), (z_lo, z_hi)), got {region!r}") from None
    if len(axes) != 3:
        raise ValueError(f"region: expected 3 (lo, hi) ranges, got {len(axes)}")
    out = tuple(_pair(a, "region") for a in axes)
    if any(lo > hi for lo, hi in out):
        raise ValueError(f"region: expected lo <= hi on every axis, got {out}")
    return out


def _positions(positions: Any) -> np.ndarray:
    names = [name for name, _ in TABLE_OBJECTS]
    if isinstance(positions, Mapping):
        if set(positions) != set(names):
            raise ValueError(f"positions: expected exactly the keys {names}, got {sorted(positions)}")
        rows: Iterable[Any] = [positions[name] for name in names]
    else:
        rows = positions
    try:
        xy = np.asarray(list(rows), dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError("positions: expected (x, y) pairs of numbers") from None
    if xy.shape != (_N_TABLE, 2):
        raise ValueError(f"positions: expected {_N_TABLE} (x, y) pairs, got shape {xy.shape}")
    if not np.all(np.isfinite(xy)):
        raise ValueError("positions: expected finite numbers")
    return xy


def _float_array(value: Any, name: str, shape: tuple[int | None, ...]) -> np.ndarray:
    if not isinstance(value, list):
        raise ValueError(f"{name}: expected a nested list of numbers")
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a nested list of numbers of shape "
                         f"{tuple('n' if s is None else s for s in shape)}") from None
    if len(value) == 0:
        arr = arr.reshape((0,) + tuple(s for s in shape[1:]))
    if arr.ndim != len(shape) or any(s is not None and a != s for a, s in zip(arr.shape, shape)):
        raise ValueError(f"{name}: expected shape {tuple('n' if s is None else s for s in shape)}, "
                         f"got {arr.shape}")
    if not _all_numbers(value):
        raise ValueError(f"{name}: expected numbers, not booleans or strings")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected finite numbers")
    return arr


def _all_numbers(value: Any) -> bool:
    if isinstance(value, list):
        return all(_all_numbers(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)
