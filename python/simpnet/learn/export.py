"""TorchScript export of a trained sampler (the file the neural planner loads).

The file (docs/sampler_contract.md, simpnet.neural) is ``torch.jit.save`` of the scripted
model, float32, saved in training mode (dropout ON: the stochastic sampler of SPEC section 4),
with two extra files in the archive:

* ``simpnet.json``: the contract's metadata (simpnet.neural.SamplerMetadata: format, version,
  planner, feature_kind, dof, robot, obstacle_encoder, max_obstacles, robot_sha256 = the
  training robot's URDF hash);
* ``training.json``: provenance (training data hash = simpnet.learn.dataset.manifest_hash of the data set,
  git commit, the full training config, epoch, losses, parameter count, joint names, torch
  version). simpnet.neural rejects unknown keys in simpnet.json, so these live apart.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import torch

from simpnet._atomic import atomic_write
from simpnet._provenance import git_commit
from simpnet.learn.config import Config
from simpnet.learn.models import SamplerBase, build_model, parameter_count
from simpnet.learn.native import native_path, write_native
from simpnet.learn.train import load_checkpoint
from simpnet.neural import METADATA_FILE, TRAINING_FILE, SamplerMetadata, jit_quietly as _jit

PARITY_ATOL = 1e-5


def model_from_checkpoint(checkpoint: str | Path | dict[str, Any]) -> tuple[SamplerBase, dict[str, Any]]:
    """The float32 CPU model of a checkpoint.pt / best.pt (its weights, in eval mode) and the payload."""
    payload = checkpoint if isinstance(checkpoint, dict) else load_checkpoint(checkpoint)
    config = Config.from_dict(payload["config"])
    meta = payload["meta"]
    model = build_model(config.model, meta["dof"], meta["max_obstacles"] or 1)
    model.load_state_dict(payload["model_state"])
    return model.float().eval(), payload


def random_inputs(model: SamplerBase, batch: int, n_obs: int, generator: torch.Generator) -> tuple[torch.Tensor, ...]:
    """Plausible random contract inputs for ``model`` (around its normalisation statistics)."""
    g = generator
    dof, f = model.dof, model.n_features
    features = model.node_mean + model.node_std * torch.randn(batch, dof, f, generator=g)
    q = (torch.rand(batch, dof, generator=g) * 2 - 1) * torch.pi
    q_target = (torch.rand(batch, dof, generator=g) * 2 - 1) * torch.pi
    boxes = model.box_mean + model.box_std * torch.randn(batch, n_obs, 6, generator=g)
    boxes[..., 3:] = boxes[..., 3:].abs()
    mask = torch.rand(batch, n_obs, generator=g) < 0.8
    mask[:, 0] = True
    return features, q, q_target, boxes * mask.unsqueeze(-1), mask


def parity_check(model: SamplerBase, scripted: torch.jit.ScriptModule, *, batch: int = 16, seed: int = 0,
                 atol: float = PARITY_ATOL) -> float:
    """Max |eager - scripted| over random inputs with dropout off; raises RuntimeError above atol."""
    g = torch.Generator().manual_seed(seed)
    counts = [model.max_obstacles] if model.max_obstacles else [1, 4, 9]
    worst = 0.0
    was_training = scripted.training
    model.eval()
    scripted.eval()
    with torch.no_grad():
        for n_obs in counts:
            inputs = random_inputs(model, batch, n_obs, g)
            for method in ("forward", "sincos"):
                a = getattr(model, method)(*inputs)
                b = getattr(scripted, method)(*inputs)
                if a.shape != b.shape:
                    raise RuntimeError(f"export parity: {method} shapes differ, {tuple(a.shape)} vs {tuple(b.shape)}")
                worst = max(worst, float((a - b).abs().max()))
    scripted.train(was_training)
    if not worst <= atol:
        raise RuntimeError(f"export parity: scripted and eager outputs differ by {worst:.3g} (> {atol})")
    return worst


def is_sampler_file(path: str | Path) -> bool:
    """True when ``path`` is a sampler file (a TorchScript archive carrying simpnet.json)."""
    try:
        with zipfile.ZipFile(path) as archive:
            return any(name.endswith("/extra/" + METADATA_FILE) for name in archive.namelist())
    except (OSError, zipfile.BadZipFile):
        return False


def check_export_target(checkpoint: str | Path, out_path: str | Path, overwrite: bool = False) -> Path:
    """``out_path`` when a sampler may be written there: never over the checkpoint itself nor
    over any file that is not a sampler (a resume checkpoint, data), and over an existing
    sampler only with ``overwrite`` (ValueError / FileExistsError naming ``out`` otherwise)."""
    out = Path(out_path)
    if out.exists() and out.resolve() == Path(checkpoint).resolve():
        raise ValueError(f"out: {str(out)!r} is the checkpoint being exported; choose another file")
    if out.is_dir():
        raise ValueError(f"out: {str(out)!r} is a folder; expected a sampler file path (.pt)")
    if out.exists() and not is_sampler_file(out):
        raise ValueError(f"out: {str(out)!r} exists and is not a sampler file (a checkpoint or other "
                         "data?); refusing to overwrite it")
    if out.exists() and not overwrite:
        raise FileExistsError(f"out: {str(out)!r} exists; pass --force (overwrite=True) to replace it")
    return out


def export(checkpoint: str | Path, out_path: str | Path, overwrite: bool = False) -> Path:
    """Write the sampler file of a training checkpoint (best.pt or checkpoint.pt) to ``out_path``.

    Scripts the model (float32, CPU), checks eager == scripted (atol 1e-5, dropout off) on
    random inputs (RuntimeError otherwise), then saves it in training mode (dropout on) with the
    ``simpnet.json`` contract metadata and ``training.json`` provenance, atomically, and the
    native engine's file beside it (suffix ``.simpnet``). Returns the .pt path. The planner loads it with ``simpnet.neural.TorchSampler(out_path)``. Refuses to write
    over the checkpoint, over a file that is not a sampler, and over an existing sampler unless
    ``overwrite`` (see :func:`check_export_target`).
    """
    check_export_target(checkpoint, out_path, overwrite)
    model, payload = model_from_checkpoint(checkpoint)
    config = Config.from_dict(payload["config"])
    meta = payload["meta"]
    scripted = _jit(torch.jit.script, model)
    parity = parity_check(model, scripted)
    scripted.train()
    contract = SamplerMetadata(planner=config.model.kind, feature_kind=config.model.feature_kind,
                               dof=int(meta["dof"]), robot=str(meta["robot"]),
                               obstacle_encoder=config.model.obstacle_encoder,
                               max_obstacles=int(model.max_obstacles),
                               robot_sha256=str(meta.get("robot_sha256", "")))
    training = {"training_data_hash": meta["data_hash"], "git_commit": git_commit(), "config": payload["config"],
                "epoch": payload["epoch"], "val_loss": payload["val_loss"], "train_loss": payload["train_loss"],
                "parameters": parameter_count(model), "joint_names": meta["joint_names"],
                "robot_spec": meta["robot_spec"], "robot_sha256": meta.get("robot_sha256", ""),
                "families": meta["families"], "n_train": meta["n_train"],
                "n_val": meta["n_val"], "n_features": model.n_features, "dropout": config.model.dropout,
                "torch_version": torch.__version__, "parity_max_abs_diff": parity,
                "checkpoint_format": payload["format"]}
    extra = {METADATA_FILE: json.dumps(contract.to_dict(), sort_keys=True),
             TRAINING_FILE: json.dumps(training, sort_keys=True)}
    out_path = Path(out_path)
    atomic_write(out_path, lambda tmp: _jit(torch.jit.save, scripted, str(tmp), _extra_files=extra))
    # The native engine's file beside it (simpnet.learn.native, docs/native_format.md).
    write_native(native_path(out_path), model.state_dict(), contract.to_dict(), config.model.dropout)
    return out_path


def read_metadata(path: str | Path) -> dict[str, Any]:
    """Both metadata files of a sampler file: {"simpnet": {...}, "training": {...}}."""
    extra = {METADATA_FILE: "", TRAINING_FILE: ""}
    _jit(torch.jit.load, str(path), map_location="cpu", _extra_files=extra)
    return {"simpnet": json.loads(extra[METADATA_FILE] or "{}"),
            "training": json.loads(extra[TRAINING_FILE] or "{}")}
