"""The training loop: MSE on (sin, cos) targets, Adam, early stopping, resumable checkpoints.

Runs in one process or, unchanged, under ``torchrun`` (one process per GPU or CPU worker,
DistributedDataParallel; gloo on CPU, nccl on CUDA; only rank 0 writes files)::

    python -m simpnet.learn --config configs/simpnet-simple.toml
    torchrun --standalone --nproc_per_node=4 -m simpnet.learn --config configs/simpnet-simple.toml

Files in the output folder (each written atomically, temp file + rename):

* ``checkpoint.pt``: the state after the last finished epoch (weights, optimiser, history):
  rerunning the same command continues from it;
* ``best.pt``: the weights of the epoch with the lowest validation loss (what to export);
* ``metrics.jsonl``: one JSON line per epoch (train_loss, val_loss, lr, samples_per_s, ...;
  val_loss is null without a validation split, and early stopping then watches train_loss);
  the same scalars go to TensorBoard event files in ``tensorboard/`` (``tensorboard --logdir
  runs``); a resumed run purges events past its checkpoint and writes the earlier epochs again
  if the event files are gone, so the curves always match checkpoint.pt;
* ``config.toml``: the resolved config of the run.

Reproducibility: python ``random``, numpy and torch are seeded from ``train.seed``; the data
order of epoch e is DistributedSampler(seed, epoch=e) and dropout is reseeded from
(seed, rank, e) at the start of every epoch, so a resumed run repeats an uninterrupted one.
"""

from __future__ import annotations

import json
import math
import os
import random
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import torch
import torch.distributed as dist
from torch import nn
from torch.utils.data import DistributedSampler

from simpnet import robot_spec
from simpnet._atomic import atomic_write, atomic_write_text
from simpnet.learn.config import Config, as_config
from simpnet.learn.dataset import Dataset, SampleSet, dataset_robot, load_dataset, make_synthetic_dataset
from simpnet.learn.models import SamplerBase, build_model, parameter_count

CHECKPOINT = "checkpoint.pt"
BEST = "best.pt"
METRICS = "metrics.jsonl"
CHECKPOINT_FORMAT = "simpnet.checkpoint"
CHECKPOINT_VERSION = 1

#: What smoke=True changes (a run of a few seconds on one CPU core).
SMOKE = {"data": {"max_paths": 48}, "train": {"epochs": 2, "batch_size": 64, "max_steps_per_epoch": 4}}


@dataclass
class TrainResult:
    """What a train() call did. ``history`` holds every epoch of the run so far (resumed epochs
    included); ``epochs_run`` only those this call trained."""
    out_dir: Path
    checkpoint: Path
    best_checkpoint: Path
    config: Config
    history: list[dict[str, Any]] = field(default_factory=list)
    best_epoch: int = -1
    best_val_loss: float = math.inf
    stopped_early: bool = False
    epochs_run: int = 0
    #: Training samples per second over this call's epochs, all ranks together (0 if none ran).
    samples_per_s: float = 0.0
    n_train: int = 0
    n_val: int = 0
    parameters: int = 0
    world_size: int = 1


class _Distributed:
    """torchrun's environment (WORLD_SIZE, RANK, LOCAL_RANK) or a single process."""

    def __init__(self, device: str):
        self.world_size = int(os.environ.get("WORLD_SIZE", "1"))
        self.rank = int(os.environ.get("RANK", "0"))
        self.local_rank = int(os.environ.get("LOCAL_RANK", "0"))
        if device == "auto":
            device = "cuda" if torch.cuda.is_available() else "cpu"
        self.device = torch.device(device)
        if self.device.type == "cuda" and self.device.index is None:
            self.device = torch.device("cuda", self.local_rank if self.world_size > 1 else torch.cuda.current_device())
        if self.device.type == "cuda":
            torch.cuda.set_device(self.device)
        self.owns_group = False
        if self.world_size > 1 and not dist.is_initialized():
            dist.init_process_group(backend="nccl" if self.device.type == "cuda" else "gloo")
            self.owns_group = True

    @property
    def is_main(self) -> bool:
        return self.rank == 0

    def all_sum(self, values: list[float]) -> list[float]:
        if self.world_size == 1:
            return values
        t = torch.tensor(values, dtype=torch.float64, device=self.device if self.device.type == "cuda" else "cpu")
        dist.all_reduce(t)
        return t.tolist()

    def close(self) -> None:
        if self.owns_group:
            dist.destroy_process_group()


class _IndexRange(torch.utils.data.Dataset):
    """A length-only data set: DistributedSampler hands out indices into the sample tensors."""

    def __init__(self, n: int):
        self.n = n

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i: int) -> int:
        return i


def _seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


def _epoch_seed(seed: int, rank: int, epoch: int) -> int:
    return (seed * 1_000_003 + rank * 7919 + epoch * 104_729 + 1) % 2**63


def _resolve(config: Config, smoke: bool, out_dir: str | Path | None, device: str | None) -> tuple[Config, Path]:
    if smoke:
        data = dict(SMOKE["data"])
        data["max_paths"] = min(config.data.max_paths or data["max_paths"], data["max_paths"])
        t = config.train
        config = config.replace(data=data, train={
            "epochs": min(t.epochs, SMOKE["train"]["epochs"]),
            "batch_size": min(t.batch_size, SMOKE["train"]["batch_size"]),
            "max_steps_per_epoch": min(t.max_steps_per_epoch or SMOKE["train"]["max_steps_per_epoch"],
                                       SMOKE["train"]["max_steps_per_epoch"])})
    if device is not None:
        config = config.replace(train={"device": device})
    out = Path(out_dir) if out_dir is not None else Path(config.out_dir or
                                                         f"runs/{'smoke-' if smoke else ''}{config.model.kind}")
    return config.replace(out_dir=str(out)), out


def _loss(model: nn.Module, batch: tuple[torch.Tensor, ...]) -> torch.Tensor:
    features, q, q_target, obstacles, mask, target = batch
    sincos = model(features, q, q_target, obstacles, mask)
    return nn.functional.mse_loss(sincos, target)


class _SinCos(nn.Module):
    """Wraps a sampler so forward() is its sincos() (what DDP calls and the loss reads)."""

    def __init__(self, model: SamplerBase):
        super().__init__()
        self.model = model

    def forward(self, features, q, q_target, obstacles, mask):  # noqa: ANN001 - plain passthrough
        return self.model.sincos(features, q, q_target, obstacles, mask)


def _val_loss(model: SamplerBase, samples: SampleSet, env: _Distributed, batch_size: int) -> float | None:
    """Mean validation MSE over all ranks (each rank takes every world_size-th sample), dropout off."""
    if len(samples) == 0:
        return None
    model.eval()
    total, count = 0.0, 0.0
    index = torch.arange(env.rank, len(samples), env.world_size)
    with torch.no_grad():
        for start in range(0, len(index), batch_size):
            batch = samples.batch(index[start:start + batch_size], env.device)
            sincos = model.sincos(*batch[:5])
            total += float(nn.functional.mse_loss(sincos, batch[5], reduction="sum"))
            count += batch[5].numel()
    model.train()
    total, count = env.all_sum([total, count])
    return total / count


def _save(path: Path, payload: dict[str, Any]) -> None:
    atomic_write(path, lambda tmp: torch.save(payload, tmp))


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    """Read a checkpoint.pt or best.pt; ValueError for anything else."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"checkpoint: no such file '{path}'")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises many kinds for a bad file
        raise ValueError(f"checkpoint: '{path}' is not a readable torch file ({err})") from None
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"checkpoint: '{path}' is not a simpnet training checkpoint")
    if payload.get("version") != CHECKPOINT_VERSION:
        raise ValueError(f"checkpoint: '{path}' has unsupported version {payload.get('version')!r}")
    return payload


TENSORBOARD = "tensorboard"
SCALARS = ("train_loss", "val_loss", "samples_per_s", "lr")


def _tensorboard(out: Path, history: list[dict]) -> Any:
    """A SummaryWriter on out/tensorboard that continues after ``history`` (the resumed epochs).

    Events of epochs past the checkpoint (a run killed between writing events and saving the
    checkpoint) are purged; when the folder holds no event files (deleted, or a run from before
    event logging) the history is written first."""
    from torch.utils.tensorboard import SummaryWriter  # noqa: PLC0415 - only training needs it

    log_dir = out / TENSORBOARD
    replay = not any(log_dir.glob("events.out.tfevents.*"))
    writer = SummaryWriter(log_dir=str(log_dir), purge_step=len(history) if history and not replay else None)
    if replay:
        for record in history:
            _log_scalars(writer, record)
    return writer


def _log_scalars(writer: Any, record: dict) -> None:
    for name in SCALARS:
        if record.get(name) is not None:
            writer.add_scalar(name, record[name], record["epoch"])
    writer.flush()


def train(config: Config | Mapping[str, Any] | str | Path, *, smoke: bool = False,
          out_dir: str | Path | None = None, device: str | None = None) -> TrainResult:
    """Train the sampler network a config describes; returns a TrainResult.

    ``config``: a Config, a dict of the TOML shape, or a TOML file (configs/*.toml).
    ``smoke``: a tiny run (48 paths, 2 epochs of 4 steps of 64 samples: seconds on a CPU); with an
    empty ``data.root`` it first writes a synthetic data set (random paths) into
    ``out_dir/smoke-data``. ``out_dir`` (default: config.out_dir, else runs/<kind>) receives
    checkpoint.pt, best.pt, metrics.jsonl and config.toml; if it already holds a checkpoint of
    the same settings (and train.resume), training continues from it. ``device``: overrides
    train.device ("auto": CUDA when available). Under torchrun every rank calls train(); rank 0
    writes the files and all ranks return the same history.
    """
    config, out = _resolve(as_config(config), smoke, out_dir, device)
    env = _Distributed(config.train.device)
    try:
        return _train(config, out, env, smoke)
    finally:
        env.close()


def _robot_of(config: Config) -> tuple[Config, Any]:
    """The config with ``data.robot`` resolved and the robot it names: ``data.robot`` when set
    (it must be the data set's robot), else the robot the data set records (``simpnet collect``
    writes it into manifest.json; data sets from before that are the UR5e's). The UR5e resolves
    to "ur5e", so its configs and checkpoints keep the digests they had."""
    recorded = dataset_robot(config.data.root)
    spec = config.data.robot or (recorded or {}).get("spec") or robot_spec.DEFAULT_ROBOT
    robot = robot_spec.load_robot(spec, argument="data.robot")
    if recorded:
        robot_spec.check_robot(recorded, robot, f"data set '{config.data.root}'",
                               verb="collected with", other="the configured robot")
    return config.replace(data={"robot": robot_spec.resolve_spec(spec)}), robot


def _train(config: Config, out: Path, env: _Distributed, smoke: bool) -> TrainResult:
    tc = config.train
    if tc.threads:
        torch.set_num_threads(tc.threads)
    if not config.data.root:
        if not smoke:
            raise ValueError("data.root: expected a data set folder (written by `simpnet collect`)")
        data_root = out / "smoke-data"
        if env.is_main and not (data_root / "manifest.json").is_file():
            spec = config.data.robot or robot_spec.DEFAULT_ROBOT
            make_synthetic_dataset(data_root, robot=robot_spec.load_robot(spec, argument="data.robot"),
                                   robot_spec=spec)
        if env.world_size > 1:
            dist.barrier()
        config = config.replace(data={"root": str(data_root)})
    config, robot = _robot_of(config)
    data = load_dataset(config.data, config.model.feature_kind, robot)
    if len(data.train) == 0:
        raise ValueError("data: no training samples after the validation split")
    if env.device.type == "cuda":
        # The whole set fits on a GPU (about 100 MB for 20k paths): no per-step host copies.
        data.train, data.val = data.train.to(env.device), data.val.to(env.device)

    _seed_everything(tc.seed)
    model = build_model(config.model, data.dof, data.max_obstacles)
    model.set_normalisation(data.stats)
    model.to(env.device)
    optimiser = torch.optim.Adam(model.parameters(), lr=tc.lr)
    meta = {"dof": data.dof, "robot": data.robot_name, "robot_spec": config.data.robot,
            "robot_sha256": robot_spec.urdf_sha256(robot),
            "joint_names": data.joint_names, "feature_kind": data.feature_kind,
            "max_obstacles": model.max_obstacles, "data_hash": data.data_hash, "families": data.families,
            "n_train": len(data.train), "n_val": len(data.val), "n_paths": list(data.n_paths),
            "parameters": parameter_count(model)}
    result = TrainResult(out_dir=out, checkpoint=out / CHECKPOINT, best_checkpoint=out / BEST, config=config,
                         n_train=len(data.train), n_val=len(data.val), parameters=meta["parameters"],
                         world_size=env.world_size)
    digest = config.model_digest()
    epochs_since_best, start_epoch = 0, 0
    patience_best = math.inf  # the last loss that beat the one before it by more than min_delta
    if tc.resume and result.checkpoint.is_file():
        ckpt = load_checkpoint(result.checkpoint)
        if ckpt.get("model_digest") != digest or ckpt["meta"].get("data_hash") != data.data_hash:
            raise ValueError(f"out_dir: '{out}' holds a checkpoint of other settings or data; choose "
                             "another out_dir, delete it, or set train.resume = false")
        model.load_state_dict(ckpt["model_state"])
        optimiser.load_state_dict(ckpt["optimizer"])
        result.history = list(ckpt["history"])
        result.best_epoch, result.best_val_loss = ckpt["best_epoch"], ckpt["best_val_loss"]
        result.stopped_early = ckpt["stopped_early"]
        epochs_since_best, start_epoch = ckpt["epochs_since_best"], ckpt["epoch"] + 1
        patience_best = ckpt.get("patience_best", result.best_val_loss)

    wrapped: nn.Module = _SinCos(model)
    if env.world_size > 1:
        wrapped = nn.parallel.DistributedDataParallel(
            wrapped, device_ids=[env.device.index] if env.device.type == "cuda" else None)
    sampler = DistributedSampler(_IndexRange(len(data.train)), num_replicas=env.world_size, rank=env.rank,
                                 shuffle=True, seed=tc.seed, drop_last=False)
    writer = None
    if env.is_main:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "config.toml", config.to_toml())
        writer = _tensorboard(out, result.history)
    steps_per_epoch = math.ceil(len(sampler) / tc.batch_size)
    if tc.max_steps_per_epoch:
        steps_per_epoch = min(steps_per_epoch, tc.max_steps_per_epoch)
    trained_samples, trained_time = 0, 0.0
    from tqdm import tqdm  # noqa: PLC0415

    try:
        for epoch in range(start_epoch, tc.epochs):
            if result.stopped_early:
                break
            sampler.set_epoch(epoch)
            order = torch.tensor(list(sampler), dtype=torch.int64)
            torch.manual_seed(_epoch_seed(tc.seed, env.rank, epoch))
            model.train()
            bar = tqdm(total=steps_per_epoch, desc=f"{config.model.kind} epoch {epoch + 1}/{tc.epochs}",
                       disable=not (tc.progress and env.is_main), leave=False, unit="step")
            loss_sum, loss_count = 0.0, 0
            t0 = time.perf_counter()
            for step in range(steps_per_epoch):
                index = order[step * tc.batch_size:(step + 1) * tc.batch_size]
                batch = data.train.batch(index, env.device)
                loss = _loss(wrapped, batch)
                optimiser.zero_grad(set_to_none=True)
                loss.backward()
                optimiser.step()
                value = float(loss.detach())
                loss_sum += value * len(index)
                loss_count += len(index)
                bar.update(1)
                bar.set_postfix(loss=f"{value:.4f}")
            bar.close()
            elapsed = time.perf_counter() - t0
            loss_sum, loss_count = env.all_sum([loss_sum, float(loss_count)])
            samples = loss_count
            trained_samples += int(samples)
            trained_time += elapsed
            train_loss = loss_sum / loss_count
            val_loss = _val_loss(model, data.val, env, max(tc.batch_size, 1024))
            criterion = train_loss if val_loss is None else val_loss
            improved = criterion < result.best_val_loss
            if improved:
                result.best_val_loss, result.best_epoch = criterion, epoch
            if criterion < patience_best - tc.min_delta:
                patience_best, epochs_since_best = criterion, 0
            else:
                epochs_since_best += 1
            result.stopped_early = bool(tc.patience and epochs_since_best >= tc.patience and epoch + 1 < tc.epochs)
            record = {"epoch": epoch, "train_loss": train_loss, "val_loss": val_loss,
                      "lr": optimiser.param_groups[0]["lr"], "steps": steps_per_epoch,
                      "samples_per_s": samples / elapsed if elapsed > 0 else 0.0,
                      "epoch_time_s": time.perf_counter() - t0, "best": improved}
            result.history.append(record)
            result.epochs_run += 1
            if env.is_main:
                state = {k: v.detach().to("cpu", torch.float32) if v.is_floating_point() else v.detach().cpu()
                         for k, v in model.state_dict().items()}
                common = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION,
                          "config": config.to_dict(), "model_digest": digest, "meta": meta,
                          "model_state": state, "epoch": epoch, "val_loss": val_loss, "train_loss": train_loss}
                if improved:
                    _save(result.best_checkpoint, common)
                _save(result.checkpoint, {**common, "optimizer": optimiser.state_dict(),
                                          "history": result.history, "best_epoch": result.best_epoch,
                                          "best_val_loss": result.best_val_loss,
                                          "epochs_since_best": epochs_since_best,
                                          "patience_best": patience_best,
                                          "stopped_early": result.stopped_early})
                # Rewritten whole from the history each epoch, so it always matches checkpoint.pt.
                atomic_write_text(out / METRICS, "".join(json.dumps(h) + "\n" for h in result.history))
                if writer is not None:
                    _log_scalars(writer, record)
    finally:
        if writer is not None:
            writer.close()
    if trained_time > 0:
        result.samples_per_s = trained_samples / trained_time
    else:  # resumed a finished run (no epoch here): the checkpoint's epochs, each of the same samples
        rates = [h["samples_per_s"] for h in result.history if h.get("samples_per_s", 0) > 0]
        result.samples_per_s = len(rates) / sum(1 / r for r in rates) if rates else 0.0
    return result
