"""The facts of the paper's workspaces (SPEC section 2): the furniture, the table objects, the
raised boxes, which seeds are the training workspaces. ``simpnet.workspaces`` builds scenes from
them and re-exports them."""

from __future__ import annotations

import numbers
from types import MappingProxyType
from typing import Any, Mapping

from simpnet._validate import _seed

#: The ten training ("seen") workspaces of each family are the layouts of seeds 0..9: the
#: default data set's and the seen evaluation's.
SEEN_SEEDS = tuple(range(10))

#: Seeds below this one are training workspaces: 0..9 the paper's ten, 10..999 more of them for
#: wider data sets (``simpnet collect --workspaces N``), never evaluated. Unseen (test)
#: workspaces are seeds from here on.
UNSEEN_START = 1000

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

def is_seen(seed: int) -> bool:
    """True when ``seed`` is a training workspace (below :data:`UNSEEN_START`): one of the ten
    :data:`SEEN_SEEDS` or one a wider data set may train on."""
    return _seed(seed) < UNSEEN_START

def _n_objects(family: str, n_objects: Any, name: str = "n_objects") -> int:
    allowed = range(len(TABLE_OBJECTS), len(TABLE_OBJECTS) + (len(RAISED_BOXES) if family == "complex" else 0) + 1)
    if n_objects is None:
        return allowed[-1]
    if isinstance(n_objects, bool) or not isinstance(n_objects, numbers.Integral) \
            or int(n_objects) not in allowed:
        raise ValueError(f"{name}: expected an int in {allowed[0]}..{allowed[-1]} for the "
                         f"{family} family, got {n_objects!r}")
    return int(n_objects)
