"""Training configuration: typed dataclasses, read from TOML files (``configs/*.toml``).

A config file has three tables, each optional (defaults below)::

    [model]                      # ModelConfig
    kind = "simpnet"             # a neural planner of simpnet.planners.REGISTRY
    obstacle_encoder = "concat"  # concat | tokens (SIMPNet kinds); MPNet: concat; KG: corners
    [data]                       # DataConfig
    root = "data/oracle"         # a data set written by `simpnet collect`
    families = ["simple"]
    [train]                      # TrainConfig
    epochs = 30

Unknown keys are an error (a typo must not silently fall back to a default). Relative paths
(``data.root``, ``data.robot`` when it is a URDF file) are taken relative to the current
directory, not to the config file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from simpnet.planners import NEURAL_PLANNERS, REGISTRY, spec

try:  # Python >= 3.11
    import tomllib as _toml
except ImportError:  # pragma: no cover - Python 3.10
    import tomli as _toml  # type: ignore[no-redef]

#: The planner kinds a model can be trained for: the neural planners of the registry.
PLANNER_KINDS = NEURAL_PLANNERS
#: Settings added after trained checkpoints existed, with their defaults (Config.model_digest).
LATER_SETTINGS = {("model", "mp_layers"): 1, ("data", "shard_fraction"): 1.0}
#: MPNet's original hidden widths (before ModelConfig.mpnet_width_multiplier).
MPNET_WIDTHS = (1280, 1024, 896, 768, 512, 384, 256, 256, 128, 64, 32)


@dataclass(frozen=True)
class ModelConfig:
    """Network sizes. ``dof`` is not here: it comes from the robot of the data set."""
    kind: str = "simpnet"
    #: "concat" (the paper: one MLP over max_obstacles boxes, zero padded), "tokens" (one shared
    #: MLP per box, masked attention, any number of boxes); MPNet only "concat"; KG-Planner
    #: "corners" (its own graph of box top-face corners). "" = the kind's default.
    obstacle_encoder: str = ""
    #: Box slots of the concat encoder; 0 = the largest box count in the training data.
    max_obstacles: int = 0
    #: Node embedding width (SIMPNet) and concat-encoder token width (all kinds).
    d_node: int = 64
    #: Hidden widths of the per-node feature MLP (F -> hidden -> d_node).
    node_hidden: tuple[int, ...] = (64,)
    #: Hidden widths of the concat obstacle MLP (max_obstacles*6 -> hidden -> dof*d_node).
    concat_hidden: tuple[int, ...] = (256, 256)
    #: Hidden widths of the per-box token MLP (6 -> hidden -> d_node).
    token_hidden: tuple[int, ...] = (64, 64)
    #: Hidden widths of the message MLP phi_e and the update MLP phi_v.
    edge_hidden: tuple[int, ...] = (64,)
    update_hidden: tuple[int, ...] = (64,)
    #: SIMPNet: message-passing layers over the kinematic chain (1 = the paper; each further
    #: layer has its own phi_e and phi_v and widens each node's view by one joint each way).
    mp_layers: int = 1
    #: Hidden widths of the per-node (sin, cos) head.
    head_hidden: tuple[int, ...] = (64,)
    dropout: float = 0.5
    #: MPNet: hidden widths = round(MPNET_WIDTHS * multiplier). 1.0 is the original network
    #: (SPEC section 4: about 4.4 M parameters, 18 MB in float32); 0.5 (1.37 M, 5.5 MB) is what
    #: the models shipped before the fair-baseline fix used.
    mpnet_width_multiplier: float = 1.0
    #: MPNet: Dropout after the last hidden layer too. False is the original PNet (SPEC section 4);
    #: True only rebuilds the networks shipped before that fix.
    mpnet_last_dropout: bool = False
    #: KG-Planner: GCN layers and their width.
    kg_layers: int = 10
    kg_width: int = 64

    def __post_init__(self) -> None:
        encoders = spec(self.kind, ("neural",), "model.kind").obstacle_encoders
        if not self.obstacle_encoder:
            object.__setattr__(self, "obstacle_encoder", encoders[0])
        if self.obstacle_encoder not in encoders:
            raise ValueError(f"model.obstacle_encoder: {self.kind} accepts {encoders}, "
                             f"got {self.obstacle_encoder!r}")
        for name in ("node_hidden", "concat_hidden", "token_hidden", "edge_hidden", "update_hidden",
                     "head_hidden"):
            value = tuple(int(v) for v in getattr(self, name))
            if any(v < 1 for v in value):
                raise ValueError(f"model.{name}: expected positive widths, got {value}")
            object.__setattr__(self, name, value)
        if self.max_obstacles < 0 or self.d_node < 1 or self.kg_layers < 1 or self.kg_width < 1:
            raise ValueError("model: expected max_obstacles >= 0 and d_node, kg_layers, kg_width >= 1")
        if isinstance(self.mp_layers, bool) or not isinstance(self.mp_layers, int) or not 1 <= self.mp_layers <= 8:
            raise ValueError(f"model.mp_layers: expected an integer in [1, 8], got {self.mp_layers!r}")
        if not 0.0 <= self.dropout < 1.0:
            raise ValueError(f"model.dropout: expected a probability in [0, 1), got {self.dropout}")
        if not self.mpnet_width_multiplier > 0:
            raise ValueError("model.mpnet_width_multiplier: expected > 0")

    @property
    def feature_kind(self) -> str:
        return REGISTRY[self.kind].feature_kind

    @property
    def mpnet_widths(self) -> tuple[int, ...]:
        return tuple(max(1, round(w * self.mpnet_width_multiplier)) for w in MPNET_WIDTHS)


@dataclass(frozen=True)
class DataConfig:
    #: Data set folder (manifest.json + shards/). Empty: only allowed with smoke=True, which
    #: then writes a small synthetic data set (random paths, not collision-checked).
    root: str = ""
    #: More data sets of the same robot whose paths join root's (e.g. DAgger rounds, ``simpnet
    #: collect --learner``); the same families, split and sample rules apply to all.
    extra_roots: tuple[str, ...] = ()
    #: Families to train on; empty = every family in the data set.
    families: tuple[str, ...] = ()
    #: The robot (simpnet.robot_spec): "" = the robot the data set records (``simpnet collect
    #: --robot``; the UR5e for data sets from before that), else a shipped robot's name
    #: ("ur5e", "panda") or a URDF file path, which must be the data set's robot.
    robot: str = ""
    #: "path": a seeded random val_fraction of the paths (both directions of a path stay in the
    #: same split; the same workspaces appear in both); "shard": whole shards go to validation.
    split: str = "path"
    val_fraction: float = 0.1
    #: Also learn from the reversed paths (growing from the goal side, SPEC section 3).
    reverse_paths: bool = True
    #: Use only the first max_paths paths (manifest order); 0 = all.
    max_paths: int = 0
    #: Use the first round(shard_fraction * n) of each shard's n paths, so every workspace keeps
    #: its share (the data-size ablation); 1 = all. Applied before max_paths.
    shard_fraction: float = 1.0
    #: Split every path segment longer than this (rad, joint-space L2) into equal steps before
    #: making samples (simpnet.interpolate_path), so the network also learns bounded steps
    #: rather than only the oracle's few long shortcuts; 0 = the oracle's waypoints as they are.
    max_step: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "families", tuple(str(f) for f in self.families))
        object.__setattr__(self, "extra_roots", tuple(str(r) for r in self.extra_roots))
        if self.extra_roots and not self.root:
            raise ValueError("data.extra_roots: expected data.root to be set too")
        if self.split not in ("path", "shard"):
            raise ValueError(f"data.split: expected 'path' or 'shard', got {self.split!r}")
        if not 0.0 <= self.val_fraction < 1.0:
            raise ValueError(f"data.val_fraction: expected a fraction in [0, 1), got {self.val_fraction}")
        if self.max_paths < 0:
            raise ValueError("data.max_paths: expected >= 0")
        if not 0.0 < self.shard_fraction <= 1.0:
            raise ValueError(f"data.shard_fraction: expected a fraction in (0, 1], got {self.shard_fraction}")
        if not self.max_step >= 0:
            raise ValueError(f"data.max_step: expected >= 0 (0 = off), got {self.max_step}")


@dataclass(frozen=True)
class TrainConfig:
    epochs: int = 30
    batch_size: int = 256
    lr: float = 3e-4
    #: Early stopping: epochs without a better validation loss before stopping (0 = never stop).
    patience: int = 5
    #: Early stopping: a validation loss counts as better (resets patience) only when it is below
    #: the best by more than this (as Lightning's and Keras' min_delta); best.pt keeps the lowest
    #: loss either way. 0 = any decrease counts.
    min_delta: float = 0.0
    seed: int = 0
    #: "auto" (CUDA when available, else CPU), "cpu", "cuda", "cuda:1", ...
    device: str = "auto"
    #: torch.set_num_threads for training on CPU; 0 leaves torch's default.
    threads: int = 0
    #: Continue from out_dir/checkpoint.pt when it exists (same config and data required).
    resume: bool = True
    #: Stop each epoch after this many optimiser steps (0 = the whole epoch); for smoke runs.
    max_steps_per_epoch: int = 0
    #: tqdm progress bar on rank 0.
    progress: bool = True

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1 or not self.lr > 0:
            raise ValueError("train: expected epochs >= 1, batch_size >= 1 and lr > 0")
        if self.patience < 0 or self.threads < 0 or self.max_steps_per_epoch < 0:
            raise ValueError("train: expected patience, threads, max_steps_per_epoch >= 0")
        if not self.min_delta >= 0:
            raise ValueError(f"train.min_delta: expected a loss difference >= 0, got {self.min_delta}")


@dataclass(frozen=True)
class Config:
    model: ModelConfig = field(default_factory=ModelConfig)
    data: DataConfig = field(default_factory=DataConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    #: Where checkpoints and logs go; "" = runs/<model.kind>.
    out_dir: str = ""

    def to_dict(self) -> dict[str, Any]:
        def plain(v: Any) -> Any:
            return list(v) if isinstance(v, tuple) else v

        return {"model": {k: plain(v) for k, v in dataclasses.asdict(self.model).items()},
                "data": {k: plain(v) for k, v in dataclasses.asdict(self.data).items()},
                "train": dataclasses.asdict(self.train), "out_dir": self.out_dir}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Config":
        unknown = set(d) - {"model", "data", "train", "out_dir"}
        if unknown:
            raise ValueError(f"config: unknown keys {sorted(unknown)} (expected model, data, train, out_dir)")
        return cls(model=_build(ModelConfig, d.get("model", {}), "model"),
                   data=_build(DataConfig, d.get("data", {}), "data"),
                   train=_build(TrainConfig, d.get("train", {}), "train"),
                   out_dir=str(d.get("out_dir", "")))

    @classmethod
    def load(cls, path: str | Path) -> "Config":
        """Read a TOML config file; ValueError naming the file for anything malformed."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"config: no such file '{path}'")
        try:
            d = _toml.loads(path.read_text(encoding="utf-8"))
        except (_toml.TOMLDecodeError, UnicodeDecodeError) as err:
            raise ValueError(f"config: '{path}' is not valid TOML: {err}") from None
        try:
            return cls.from_dict(d)
        except (TypeError, ValueError) as err:
            raise ValueError(f"config '{path}': {err}") from None

    def replace(self, **sections: Mapping[str, Any]) -> "Config":
        """A copy with some fields changed: ``cfg.replace(train={"epochs": 2})``."""
        d = self.to_dict()
        for name, changes in sections.items():
            if name == "out_dir":
                d["out_dir"] = changes
            else:
                d[name] = {**d[name], **changes}
        return Config.from_dict(d)

    def to_toml(self) -> str:
        """The config as TOML text (Config.load reads it back)."""
        lines = [f"out_dir = {json.dumps(self.out_dir)}"]
        for section, values in self.to_dict().items():
            if section == "out_dir":
                continue
            lines.append(f"\n[{section}]")
            lines += [f"{k} = {json.dumps(v)}" for k, v in values.items()]
        return "\n".join(lines) + "\n"

    def model_digest(self) -> str:
        """Hash of the settings a checkpoint's weights depend on (model + data + seed)."""
        d = self.to_dict()
        # Settings added after checkpoints existed count only away from their defaults, so those
        # checkpoints still resume.
        for (section, name), default in LATER_SETTINGS.items():
            if d[section].get(name) == default:
                del d[section][name]
        keep = {"model": d["model"], "data": {k: v for k, v in d["data"].items()},
                "seed": d["train"]["seed"], "batch_size": d["train"]["batch_size"], "lr": d["train"]["lr"]}
        return hashlib.sha256(json.dumps(keep, sort_keys=True).encode()).hexdigest()[:16]


def _build(cls: type, values: Mapping[str, Any], section: str) -> Any:
    if not isinstance(values, Mapping):
        raise ValueError(f"[{section}]: expected a table, got {type(values).__name__}")
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = set(values) - names
    if unknown:
        raise ValueError(f"[{section}]: unknown keys {sorted(unknown)} (expected some of {sorted(names)})")
    kwargs = {}
    for f in dataclasses.fields(cls):
        if f.name in values:
            v = values[f.name]
            kwargs[f.name] = tuple(v) if isinstance(v, list) else v
    return cls(**kwargs)


def as_config(config: "Config | Mapping[str, Any] | str | Path") -> Config:
    """A Config from a Config, a dict of the TOML shape, or a TOML file path."""
    if isinstance(config, Config):
        return config
    if isinstance(config, Mapping):
        return Config.from_dict(config)
    if isinstance(config, (str, Path)):
        return Config.load(config)
    raise ValueError(f"config: expected a Config, a dict or a TOML path, got {type(config).__name__}")
