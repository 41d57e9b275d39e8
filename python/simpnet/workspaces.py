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
("seen") workspaces of each family; seeds ``10..999`` are further training workspaces a wider
data set may use (never evaluated); seeds from :data:`UNSEEN_START` (1000) on give "unseen"
workspaces with the same obstacle count. The same seed gives the same table-object placement in both families. Layouts
and queries draw from numpy ``Generator`` streams (PCG64 via :class:`numpy.random.SeedSequence`),
whose output numpy keeps stable across platforms and versions, so a seed names one workspace.

Evaluation should run on identical problems every time: build a :class:`QuerySet` once
(:func:`make_query_set`), ``save`` it, and ``load`` it for every planner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from simpnet import _core
from simpnet._validate import FAMILIES, _count, _family, _finite, _pair, _seed
from simpnet.layout_facts import (FURNITURE, PAPER_UNSEEN_LAYOUT, RAISED_BOXES, SEEN_SEEDS,
                                  TABLE_OBJECTS, TABLE_SLABS, UNSEEN_START, WALL, _n_objects, is_seen)
from simpnet.queries import (QUERY_REGION, QUERY_SET_FORMAT, QUERY_SET_VERSION,
                             QuerySet, hard_mask, is_hard,
                             query_joint_bounds, sample_queries, sample_with_hard)
from simpnet.scene import Scene, box_rows

__all__ = [
    "FAMILIES",
    "FURNITURE",
    "PAPER_UNSEEN_LAYOUT",
    "QUERY_REGION",
    "QUERY_SET_FORMAT",
    "QUERY_SET_VERSION",
    "RAISED_BOXES",
    "SEEN_SEEDS",
    "UNSEEN_START",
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
    "random_oriented_scene",
    "sample_queries",
    "sample_with_hard",
    "table_positions",
    "unseen_seeds",
]


# Stream tags: layouts and queries of one seed draw from independent streams.
_LAYOUT_STREAM = 0
_MAX_LAYOUT_ATTEMPTS = 1000
_TRIES_PER_OBJECT = 200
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


def unseen_seeds(n: int, start: int = UNSEEN_START) -> tuple[int, ...]:
    """``n`` consecutive seeds from ``start`` (default :data:`UNSEEN_START`), none of them a
    training workspace."""
    n = _count(n, "n")
    start = _seed(start, "start")
    if start < UNSEEN_START:
        raise ValueError(f"start: expected a seed >= {UNSEEN_START} (below it are training workspaces), got {start}")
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
    return box_rows(scene, skip=FURNITURE)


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


def random_oriented_scene(seed: int, n_obstacles: int | None = None) -> Scene:
    """A seeded scene of randomly posed boxes and cylinders around the arm (10-25 of them, a
    third cylinders; or ``n_obstacles``, alternating): stress scenes for the collision backends,
    not a workspace of the paper."""
    rng = np.random.default_rng(_seed(seed))
    n = int(rng.integers(10, 26)) if n_obstacles is None else _count(n_obstacles, "n_obstacles")
    scene = Scene()
    for i in range(n):
        center = rng.uniform([-0.9, -0.9, -0.2], [0.9, 0.9, 1.0])
        quat = rng.normal(size=4)
        if (i % 3 if n_obstacles is None else i % 2):
            scene.add_box(center, rng.uniform(0.03, 0.4, size=3), quat)
        else:
            scene.add_cylinder(center, rng.uniform(0.01, 0.12), rng.uniform(0.05, 0.4), quat)
    return scene
