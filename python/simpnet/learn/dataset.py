"""Training samples from a collected data set, as a few compact float32 tensors.

A sample (SPEC section 3) is (waypoint t, target = the path's last waypoint, the workspace's
boxes) -> waypoint t + 1; with ``reverse_paths`` each path also gives the samples of its
reverse (growing from the goal side). Samples are stored column-wise (one tensor per field,
no per-sample Python objects); boxes are stored once per shard and gathered per batch.
Node features are computed once, up front, by the planner's own C++ code
(:func:`simpnet.learn.features.node_features_batch`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import torch
from torch import Tensor

from simpnet import _core, workspaces
from simpnet.robot_spec import robot_record as _robot_record
from simpnet.data import shards as shard_io
from simpnet.learn.config import DataConfig
from simpnet.learn.features import feature_count, node_features_batch
from simpnet.learn.models import box_corners

#: Standard deviations below this are treated as constant features (divided by 1, not by ~0).
MIN_STD = 1e-4


@dataclass
class SampleSet:
    """N samples; ``shard[i]`` indexes the box table ``boxes``/``mask`` of sample i."""
    features: Tensor   # (N, dof, F) float32
    q: Tensor          # (N, dof) float32
    q_target: Tensor   # (N, dof) float32
    q_next: Tensor     # (N, dof) float32
    shard: Tensor      # (N,) int64
    boxes: Tensor      # (S, n_obs, 6) float32, padding rows zero
    mask: Tensor       # (S, n_obs) bool

    def __len__(self) -> int:
        return len(self.q)

    def subset(self, index: Tensor) -> "SampleSet":
        return SampleSet(self.features[index], self.q[index], self.q_target[index], self.q_next[index],
                         self.shard[index], self.boxes, self.mask)

    def to(self, device: torch.device | str) -> "SampleSet":
        """The same samples with every tensor on ``device`` (e.g. the whole set on the GPU once)."""
        return SampleSet(*(t.to(device) for t in (self.features, self.q, self.q_target, self.q_next,
                                                  self.shard, self.boxes, self.mask)))

    def batch(self, index: Tensor, device: torch.device | str = "cpu") -> tuple[Tensor, ...]:
        """(node_features, q, q_target, obstacles, obstacle_mask, target_sincos) on ``device``."""
        index = index.to(self.q.device)
        shard = self.shard[index]
        q_next = self.q_next[index]
        target = torch.stack([torch.sin(q_next), torch.cos(q_next)], dim=-1)
        tensors = (self.features[index], self.q[index], self.q_target[index], self.boxes[shard],
                   self.mask[shard], target)
        return tuple(t.to(device, non_blocking=True) for t in tensors)


@dataclass
class Dataset:
    train: SampleSet
    val: SampleSet
    dof: int
    robot_name: str
    joint_names: list[str]
    feature_kind: str
    #: Box slots of the tensors (the largest box count of any selected shard).
    max_obstacles: int
    #: manifest_hash() of the data set (its manifest less the run-only keys).
    data_hash: str
    families: list[str]
    n_paths: tuple[int, int]   # (train, val)
    stats: dict[str, Tensor]


def dataset_robot(root: str | Path) -> dict | None:
    """The robot record (simpnet.robot_spec.robot_record) a data set's manifest.json holds, or
    None for a data set written before data sets recorded their robot (the UR5e's) and for a
    folder without a manifest (load_dataset reports that)."""
    if not (Path(root) / shard_io.MANIFEST).is_file():
        return None
    record = shard_io.load_manifest(root).get("robot")
    if record is not None and not isinstance(record, dict):
        raise ValueError(f"data.root: manifest 'robot' in '{root}' is not a robot record")
    return record


#: Manifest keys that describe a collection run, not the data it holds: left out of the hash.
RUN_ONLY_KEYS = ("last_run_seconds",)


def manifest_hash(root: str | Path) -> str:
    """sha256 of the data set's manifest without its run-only keys (canonical JSON): the same
    data collected again, at another speed, has the same hash; other settings, shards or robot
    give another."""
    path = Path(root) / shard_io.MANIFEST
    if not path.is_file():
        raise FileNotFoundError(f"data.root: no data set at '{root}' (missing {shard_io.MANIFEST})")
    manifest = json.loads(path.read_text())
    content = {k: v for k, v in manifest.items() if k not in RUN_ONLY_KEYS}
    return hashlib.sha256(json.dumps(content, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def data_hash(config: DataConfig) -> str:
    """manifest_hash() of the data set; with extra roots, of the manifests' hashes in
    order (so adding a DAgger round gives a new hash, and a checkpoint of other data is not
    resumed)."""
    hashes = [manifest_hash(config.root)]
    robot = dataset_robot(config.root) if config.extra_roots else None
    for i, extra in enumerate(config.extra_roots):
        try:
            hashes.append(manifest_hash(extra))
        except FileNotFoundError as err:
            raise FileNotFoundError(str(err).replace("data.root", f"data.extra_roots[{i}]")) from None
        if dataset_robot(extra) != robot:
            raise ValueError(f"data.extra_roots[{i}]: '{extra}' was collected with another robot "
                             f"than data.root '{config.root}'")
    return hashes[0] if len(hashes) == 1 else hashlib.sha256(",".join(hashes).encode()).hexdigest()


def _iter_roots(config: DataConfig, families: tuple[str, ...] | None):
    for root in (config.root, *config.extra_roots):
        yield from shard_io.iter_paths(Path(root), families)


def load_dataset(config: DataConfig, feature_kind: str, robot: _core.Robot, *, split_seed: int = 0) -> Dataset:
    """Read the shards under ``config.root`` (then ``config.extra_roots``), build samples,
    split train/validation, compute the z-score statistics on the training split."""
    feature_count(feature_kind)
    root = Path(config.root)
    digest = data_hash(config)
    families = tuple(config.families) or None
    # Per path: its shard and its waypoints; each shard's first shard_fraction of its paths, then
    # the first max_paths paths in manifest order.
    shard_boxes: list[np.ndarray] = []
    path_shard: list[int] = []
    paths: list[np.ndarray] = []
    seen_families: list[str] = []
    for s, entry in enumerate(_iter_roots(config, families)):
        if entry.family not in seen_families:
            seen_families.append(entry.family)
        shard_boxes.append(np.asarray(entry.boxes, dtype=np.float64).reshape(-1, 6))
        for p in entry.paths[:round(len(entry.paths) * config.shard_fraction)]:
            if p.shape[1] != robot.dof:
                raise ValueError(f"data.robot: the data set has {p.shape[1]}-joint paths but robot "
                                 f"'{robot.name}' has {robot.dof} joints")
            paths.append(_core.interpolate_path(p, config.max_step) if config.max_step > 0 else p)
            path_shard.append(s)
        if config.max_paths and len(paths) >= config.max_paths:
            paths, path_shard = paths[:config.max_paths], path_shard[:config.max_paths]
            break
    if not paths:
        raise ValueError(f"data: no paths in '{root}' for families {list(families or [])}")
    n_shards = len(shard_boxes)
    path_shard_arr = np.asarray(path_shard, dtype=np.int64)
    val_path = _split(config, path_shard_arr, n_shards, split_seed)

    # Samples, column-wise: for a path of m waypoints, m - 1 forward (+ m - 1 reversed) samples.
    lengths = np.fromiter((len(p) for p in paths), dtype=np.int64, count=len(paths))
    waypoints = np.concatenate(paths)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    n_steps = lengths - 1
    sample_path = np.repeat(np.arange(len(paths)), n_steps)
    t = np.arange(len(sample_path)) - np.repeat(np.cumsum(n_steps) - n_steps, n_steps)
    first, last = starts[sample_path], starts[sample_path] + lengths[sample_path] - 1
    cur, nxt, tgt = first + t, first + t + 1, last
    if config.reverse_paths:
        rcur, rnxt = last - t, last - t - 1
        cur, nxt, tgt = np.concatenate([cur, rcur]), np.concatenate([nxt, rnxt]), np.concatenate([tgt, first])
        sample_path = np.concatenate([sample_path, sample_path])
    q, q_next, q_target = waypoints[cur], waypoints[nxt], waypoints[tgt]
    features = node_features_batch(robot, q, q_target, feature_kind)

    n_obs = max(len(b) for b in shard_boxes)
    boxes = np.zeros((n_shards, n_obs, 6), dtype=np.float32)
    mask = np.zeros((n_shards, n_obs), dtype=bool)
    for s, b in enumerate(shard_boxes):
        boxes[s, :len(b)] = b
        mask[s, :len(b)] = True
    all_samples = SampleSet(torch.from_numpy(features), torch.from_numpy(q.astype(np.float32)),
                            torch.from_numpy(q_target.astype(np.float32)),
                            torch.from_numpy(q_next.astype(np.float32)),
                            torch.from_numpy(path_shard_arr[sample_path]), torch.from_numpy(boxes),
                            torch.from_numpy(mask))
    is_val = torch.from_numpy(val_path[sample_path])
    train = all_samples.subset(torch.nonzero(~is_val).squeeze(1))
    val = all_samples.subset(torch.nonzero(is_val).squeeze(1))
    return Dataset(train=train, val=val, dof=robot.dof, robot_name=robot.name,
                   joint_names=list(robot.joint_names), feature_kind=feature_kind, max_obstacles=n_obs,
                   data_hash=digest, families=seen_families,
                   n_paths=(int((~val_path).sum()), int(val_path.sum())), stats=compute_stats(train))


def _split(config: DataConfig, path_shard: np.ndarray, n_shards: int, seed: int) -> np.ndarray:
    """Boolean per path: True = validation."""
    n = len(path_shard)
    rng = np.random.default_rng(seed)
    if config.val_fraction == 0 or n < 2:
        return np.zeros(n, dtype=bool)
    if config.split == "shard":
        if n_shards < 2:
            raise ValueError("data.split: 'shard' needs at least two shards; use split = 'path'")
        k = min(n_shards - 1, max(1, int(np.ceil(config.val_fraction * n_shards))))
        val_shards = rng.permutation(n_shards)[:k]
        return np.isin(path_shard, val_shards)
    k = min(n - 1, max(1, int(np.ceil(config.val_fraction * n))))
    val = np.zeros(n, dtype=bool)
    val[rng.permutation(n)[:k]] = True
    return val


def compute_stats(samples: SampleSet) -> dict[str, Tensor]:
    """z-score statistics of a split: node features per (joint, feature); boxes and box
    top-face corners per coordinate, over the real boxes of the shards the split uses."""
    def std(x: Tensor, dim: int) -> Tensor:
        s = x.std(dim=dim, unbiased=False)
        return torch.where(s < MIN_STD, torch.ones_like(s), s)

    stats: dict[str, Tensor] = {}
    if len(samples) and samples.features.shape[-1]:
        f = samples.features.double()
        stats["node_mean"], stats["node_std"] = f.mean(0).float(), std(f, 0).float()
    used = torch.unique(samples.shard) if len(samples) else torch.arange(len(samples.boxes))
    real = samples.boxes[used][samples.mask[used]].double()          # (n_real, 6)
    if len(real):
        stats["box_mean"], stats["box_std"] = real.mean(0).float(), std(real, 0).float()
        corners = box_corners(real).reshape(-1, 3)
        stats["corner_mean"], stats["corner_std"] = corners.mean(0).float(), std(corners, 0).float()
    return stats


def make_synthetic_dataset(root: str | Path, *, robot: _core.Robot | None = None,
                           families: Sequence[str] = ("simple",), workspace_seeds: Sequence[int] = (0, 1),
                           paths_per_workspace: int = 16, shard_size: int = 8, seed: int = 0,
                           robot_spec: str | None = None) -> Path:
    """Write a small data set of random paths (NOT collision-checked, NOT oracle paths) in the
    shard format of ``simpnet collect``: for tests and smoke runs without a collected data set.

    Each path runs from a random start to a random goal in 3-8 waypoints along the straight
    joint-space line plus noise; boxes are the network boxes of the named workspaces. The
    manifest records ``robot`` (with ``robot_spec``, what training loads it from: default
    simpnet.robot_spec.spec_of(robot)).
    """
    robot = robot or _core.Robot.ur5e()
    record = _robot_record(robot, robot_spec)
    root = Path(root)
    rng = np.random.default_rng(seed)
    dof = robot.dof
    entries = []
    for family in families:
        for ws in workspace_seeds:
            scene = workspaces.generate(family, ws)
            boxes = workspaces.network_boxes(scene)
            for index, first in enumerate(range(0, paths_per_workspace, shard_size)):
                n = min(shard_size, paths_per_workspace - first)
                paths, queries = [], []
                for _ in range(n):
                    start, goal = rng.uniform(-np.pi, np.pi, (2, dof))
                    m = int(rng.integers(3, 9))
                    s = np.linspace(0, 1, m)[:, None]
                    path = start + s * (goal - start)
                    path[1:-1] += rng.normal(0, 0.1, (m - 2, dof))
                    paths.append(path)
                    queries.append((start, goal))
                name = shard_io.shard_name(family, ws, index)
                meta = {"family": family, "workspace_seed": ws, "index": index,
                        "config_digest": "synthetic", "robot": robot.name}
                sha = shard_io.write_shard(root / "shards" / name, paths=paths, queries=np.asarray(queries),
                                           attempted=n, boxes=boxes, scene_json=json.dumps(scene.to_dict()),
                                           meta=meta)
                entries.append({"file": name, "family": family, "workspace_seed": ws, "index": index,
                                "paths": n, "attempted": n, "waypoints": int(sum(len(p) for p in paths)),
                                "sha256": sha})
    config = {"synthetic": True, "families": list(families), "workspace_seeds": list(workspace_seeds),
              "paths_per_workspace": paths_per_workspace, "seed": seed, "robot": robot.name}
    digest = hashlib.sha256(json.dumps(config, sort_keys=True).encode()).hexdigest()[:16]
    shard_io.write_manifest(root, {"format": "simpnet.dataset", "version": shard_io.SHARD_VERSION,
                                   "config": config, "config_digest": digest, "robot": record,
                                   "complete": True,
                                   "paths": sum(e["paths"] for e in entries), "shards": entries,
                                   "last_run_seconds": 0.0})
    return root
