"""The planner registry: every name ``simpnet.plan`` accepts, what kind of planner it is and,
for the learned ones, what their sampler reads, which network class trains it and which model
file ships with it. Planning, training, export, evaluation and the command line read this one
table; adding a planner is a row here and its implementation.

Classical planners are OMPL's, built in the C++ core by name (``_core.classical_planner_names``);
neural planners run the core's bidirectional planner with a learned sampler.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from simpnet import _core

__all__ = ["CLASSICAL_PLANNERS", "MODEL_DIRS", "NEURAL_PLANNERS", "PLANNERS", "PlannerSpec",
           "REGISTRY", "find_model", "spec"]


@dataclass(frozen=True)
class PlannerSpec:
    """One planner.

    ``kind``: "classical" (OMPL, no model) or "neural" (a learned sampler). For neural planners:
    ``feature_kind`` is the node features the core computes for the sampler ("full", "relaxed",
    "none"); ``obstacle_encoders`` the obstacle encoders its network takes (the first is the
    default); ``model_class`` the class in ``simpnet.learn.models`` that trains it;
    ``default_family`` the workspace family whose shipped model serves when no general
    ``<name>.pt`` ships. ``label`` is how tables name it.
    """

    name: str
    kind: str
    label: str
    feature_kind: str = ""
    obstacle_encoders: tuple[str, ...] = ()
    model_class: str = ""
    default_family: str = "complex"

    @property
    def neural(self) -> bool:
        return self.kind == "neural"


_NEURAL = (
    PlannerSpec("simpnet", "neural", "SIMPNet", "full", ("concat", "tokens"), "SIMPNet"),
    PlannerSpec("simpnet-relaxedfk", "neural", "RelaxedFK-SIMPNet", "relaxed", ("concat", "tokens"), "SIMPNet"),
    PlannerSpec("mpnet", "neural", "MPNet", "none", ("concat",), "MPNet"),
    PlannerSpec("kg-planner", "neural", "KG-Planner", "none", ("corners",), "KGPlanner"),
)
_LABELS = {"rrt-connect": "Bi-RRT", "informed-rrt-star": "IRRT*", "rrt-star": "RRT*", "bit-star": "BIT*"}

REGISTRY: dict[str, PlannerSpec] = {
    **{p.name: p for p in _NEURAL},
    **{n: PlannerSpec(n, "classical", _LABELS.get(n, n)) for n in _core.classical_planner_names()},
}
"""Planner name -> PlannerSpec, neural planners first."""

NEURAL_PLANNERS: tuple[str, ...] = tuple(n for n, p in REGISTRY.items() if p.neural)
CLASSICAL_PLANNERS: tuple[str, ...] = tuple(n for n, p in REGISTRY.items() if not p.neural)
PLANNERS: tuple[str, ...] = tuple(REGISTRY)


def spec(planner: Any, kinds: Sequence[str] = ("neural", "classical"), argument: str = "planner") -> PlannerSpec:
    """The PlannerSpec of ``planner``; ValueError naming ``argument`` unless it is a registered
    planner of one of ``kinds``."""
    names = [n for n, p in REGISTRY.items() if p.kind in kinds]
    if not isinstance(planner, str) or planner not in names:
        raise ValueError(f"{argument}: expected one of {', '.join(map(repr, names))}, got {planner!r}")
    return REGISTRY[planner]


#: Where shipped samplers are looked for: ./models, the source checkout's models/ and the
#: installed package's simpnet/models/ (the wheel carries the repository's models/ there).
MODEL_DIRS: tuple[Path, ...] = (
    Path("models"),
    Path(__file__).resolve().parent.parent.parent / "models",
    Path(__file__).resolve().parent / "models",
)


def find_model(planner: str, family: str | None = None,
               models_dir: str | os.PathLike | None = None) -> Path | None:
    """The sampler file of neural ``planner``, or None: the one lookup every caller uses.

    With a ``family``: ``<planner>-<family>.pt`` (the model trained on that family), then the
    general ``<planner>.pt``. Without: ``<planner>.pt``, then ``<planner>-<default_family>.pt``.
    The most specific model first, in ``models_dir`` when given, else in :data:`MODEL_DIRS`.
    """
    p = spec(planner, ("neural",))
    names = ([f"{planner}-{family}.pt", f"{planner}.pt"] if family is not None
             else [f"{planner}.pt", f"{planner}-{p.default_family}.pt"])
    dirs = [Path(models_dir)] if models_dir is not None else MODEL_DIRS
    for directory in dirs:
        for name in names:
            if (directory / name).is_file():
                return (directory / name).resolve()
    return None
