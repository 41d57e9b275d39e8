"""DAgger-style aggregation for ``simpnet collect --learner MODEL`` (MPNet's active continual
learning): every query of a shard is planned by a trained model first, and the oracle is asked
for a path only where the model fails. Such a data set holds the model's failures, to be
trained on together with the base data set (``DataConfig.extra_roots``);
``scripts/dagger.py`` runs the rounds (collect the failures, retrain, repeat).

A learner shard is, like any shard, a pure function of its settings: the model's plan of a
query is seeded with the query's seed, and the model file is part of the data set's digest
(its sha256), so a resumed collection gives the bytes of an uninterrupted one.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from simpnet import _core, workspaces
from simpnet._provenance import sha256_file


@dataclass(frozen=True)
class LearnerConfig:
    """The model whose failures a collection keeps (``CollectConfig.learner``)."""
    #: A sampler file (``simpnet export``), made absolute; "" = plain collection (every query
    #: goes to the oracle).
    model: str = ""
    #: The model's planning call: pure neural (no classical fallback), seeded, this time limit (s).
    time_limit: float = 5.0
    #: False: the paper's fixed replanning rounds (the mode whose failures the tables count);
    #: True: restart until the time limit (``anytime=True``).
    anytime: bool = False
    #: Dropout in the model's obstacle encoder (``encoder_dropout``): True, the paper's sampler and
    #: what every learner collection before simpnet.plan's default changed to False planned with
    #: (pinned here, so a resumed or repeated collection plans as the stored one did); False, the
    #: library's default, where the model has an encoder.
    encoder_dropout: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.encoder_dropout, bool):
            raise ValueError(f"learner.encoder_dropout: expected true or false, got {self.encoder_dropout!r}")
        if not self.model:
            return
        path = Path(self.model)
        if not path.is_file():
            raise FileNotFoundError(f"learner.model: no sampler file at {self.model!r}")
        object.__setattr__(self, "model", str(path.resolve()))
        if not self.time_limit > 0:
            raise ValueError(f"learner.time_limit: expected > 0 s, got {self.time_limit}")
        self.planner  # noqa: B018 - validates the file's metadata now, not in a worker

    @property
    def planner(self) -> str:
        """The neural planner the model's metadata names (ValueError for a file that is not one)."""
        from simpnet.neural import SamplerMetadata, declared_metadata

        data = declared_metadata(self.model)
        if not data:
            raise ValueError(f"learner.model: {self.model!r} is not a sampler file (simpnet export "
                             "writes one)")
        return SamplerMetadata.from_dict(data, "learner.model metadata").planner

    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        if d["encoder_dropout"]:  # the settings before the field existed keep their digest
            del d["encoder_dropout"]
        return d

    def digest_fields(self) -> dict[str, Any]:
        """What the data set's digest covers: the settings and the model file's contents."""
        return {**self.to_dict(), "model_sha256": sha256_file(self.model)}


class Learner:
    """Plans a shard's queries with the model, in one workspace (loaded once per process)."""

    def __init__(self, config: LearnerConfig, checker: _core.CollisionChecker, scene: _core.Scene):
        self.config = config
        self.checker = checker
        self.planner = config.planner
        # What the model sees: the workspace's network boxes, as in the evaluation (the paper's
        # view, furniture hidden); collision checking uses the whole scene.
        self.obstacles = workspaces.network_boxes(scene)

    def solves(self, start: np.ndarray, goal: np.ndarray, seed: int) -> bool:
        from simpnet.neural import SPEC_REPLAN_ATTEMPTS
        from simpnet.planning import plan

        result = plan(start, goal, self.checker, planner=self.planner, model=self.config.model,
                      time_limit=self.config.time_limit, seed=seed, obstacles=self.obstacles,
                      anytime=self.config.anytime, encoder_dropout=self.config.encoder_dropout,
                      replan_attempts=SPEC_REPLAN_ATTEMPTS)  # every stored learner collection's rounds
        return bool(result.success)
