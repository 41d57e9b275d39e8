"""The neural planners (SPEC.md section 5) with TorchScript samplers.

The bidirectional loop, contraction, checking and replanning run in C++
(``simpnet._core.plan_neural``) with the GIL released; the C++ planner calls back into a
:class:`TorchSampler` (holding the GIL only for that call) for each batch of proposals. The
file format and the tensor contract are in ``docs/sampler_contract.md``:

* a TorchScript file written by ``torch.jit.save`` whose ``forward(node_features [B, dof, F]
  f32, q [B, dof] f32, q_target [B, dof] f32, obstacles [B, n_obs, 6] f32, obstacle_mask
  [B, n_obs] bool) -> [B, dof] f32`` returns the next configuration in radians;
* its metadata as the extra file ``simpnet.json`` inside the archive (:class:`SamplerMetadata`;
  the file itself: :mod:`simpnet.sampler_file`, its names re-exported here).

torch is imported only when a sampler is loaded, so ``import simpnet`` stays light.
"""

from __future__ import annotations

import json
import logging
import os
import threading
from pathlib import Path
from typing import Any, Callable

import numpy as np

from simpnet import _core, planners
from simpnet.robot_spec import check_robot
from simpnet.sampler_file import (  # noqa: F401 - re-exported: simpnet.neural is where users find them
    METADATA_FILE,
    SAMPLER_FORMAT,
    SAMPLER_VERSION,
    TRAINING_FILE,
    SamplerMetadata,
    SamplerOutputError,
    _check_archive,
    _torch,
    jit_quietly,
    save_sampler,
)
from simpnet.scene import box_rows

__all__ = [
    "METADATA_FILE",
    "SamplerMetadata",
    "SamplerOutputError",
    "TorchSampler",
    "declared_metadata",
    "default_model_path",
    "jit_quietly",
    "replan_resolutions_for",
    "load_sampler",
    "load_native",
    "native_path",
    "BACKENDS",
    "plan_neural",
    "save_sampler",
]

logger = logging.getLogger("simpnet.neural")


def replan_resolutions_for(resolution: float) -> list[float]:
    """SPEC's replanning schedule (the NeuralPlannerOptions defaults, 0.04, 0.04, 0.03, 0.02,
    0.02 at resolution 0.05) scaled to another collision-check ``resolution``."""
    defaults = _core.NeuralPlannerOptions()
    return [r * resolution / defaults.resolution for r in defaults.replan_resolutions]


# Every TorchSampler call seeds torch's global CPU generator (TorchScript dropout draws from it)
# and restores it afterwards; one lock makes seed + forward atomic across threads and samplers.
_TORCH_RNG_LOCK = threading.Lock()


class TorchSampler:
    """A TorchScript sampler as the Python callable the C++ planner asks for proposals.

    ``model`` is a sampler file (with its ``simpnet.json`` metadata) or a loaded module (then
    ``metadata`` is required). ``dropout``: None keeps the training flag the module was saved
    with (samplers are exported in training mode: dropout on, the stochastic sampler); False
    calls ``eval()`` (deterministic: what the libtorch comparison uses); True ``train()``.
    ``num_threads`` sets torch's intra-op threads (process-wide) when given.

    Calls run under ``torch.no_grad()`` (not inference_mode, which can fail for scripted modules
    after calls with grad). A call with a seed seeds torch's global CPU generator for that call
    and restores it afterwards, under one process-wide lock, so a seeded plan gives the same
    proposals whatever other threads do. Safe to share between threads.
    """

    def __init__(self, model: str | os.PathLike | Any, device: str = "cpu", *,
                 metadata: SamplerMetadata | None = None, dropout: bool | None = None,
                 num_threads: int | None = None):
        torch = _torch()
        self.device = torch.device(device)
        self.path: Path | None = None
        if isinstance(model, (str, os.PathLike)):
            self.path = Path(model)
            if not self.path.is_file():
                raise FileNotFoundError(f"model: no sampler file at {str(self.path)!r}")
            _check_archive(self.path)
            extra = {METADATA_FILE: ""}
            try:
                module = jit_quietly(torch.jit.load, str(self.path), map_location=self.device,
                                      _extra_files=extra)
            except Exception as e:  # torch raises RuntimeError subclasses for bad archives
                raise ValueError(f"model: {str(self.path)!r} is not a TorchScript file ({e})") from None
            if metadata is None:
                if not extra[METADATA_FILE]:
                    raise ValueError(f"model: {str(self.path)!r} has no {METADATA_FILE} metadata "
                                     "(write it with simpnet.neural.save_sampler)")
                try:
                    data = json.loads(extra[METADATA_FILE])
                except (ValueError, RecursionError) as e:  # bad UTF-8 or JSON, too deeply nested
                    raise ValueError(f"model: {METADATA_FILE} in {str(self.path)!r} is not JSON ({e})") from None
                metadata = SamplerMetadata.from_dict(data, f"model {METADATA_FILE}")
        else:
            if not isinstance(model, torch.nn.Module):
                raise ValueError("model: expected a sampler file path or a torch module, got "
                                 f"{type(model).__name__}")
            if metadata is None:
                raise ValueError("metadata: required when model is a module, not a file")
            module = model.to(self.device)
        if not isinstance(metadata, SamplerMetadata):
            raise ValueError(f"metadata: expected a SamplerMetadata, got {type(metadata).__name__}")
        if dropout is not None:
            module.train(bool(dropout))
        if num_threads is not None:
            if isinstance(num_threads, bool) or not isinstance(num_threads, int) or num_threads < 1:
                raise ValueError(f"num_threads: expected an integer >= 1, got {num_threads!r}")
            torch.set_num_threads(num_threads)
        self.module = module
        self.metadata = metadata

    @property
    def feature_kind(self) -> str:
        return self.metadata.feature_kind

    @property
    def has_obstacle_encoder(self) -> bool:
        """Whether the module has an ``encoder`` submodule (what ``encoder_dropout=False`` puts in
        eval mode)."""
        return isinstance(getattr(self.module, "encoder", None), _torch().nn.Module)

    @property
    def dof(self) -> int:
        return self.metadata.dof

    @property
    def max_obstacles(self) -> int:
        return self.metadata.max_obstacles

    def __call__(self, node_features: np.ndarray, q: np.ndarray, q_target: np.ndarray,
                 obstacles: np.ndarray, obstacle_mask: np.ndarray, seed: int | None = None, *,
                 encoder_dropout: bool = True) -> np.ndarray:
        """Proposals (B, dof) float32 for float32 inputs of the contract's shapes.

        ``encoder_dropout=False``: the module's ``encoder`` in eval mode for this call (its flag
        restored after), dropout left as it is in the rest; ValueError for a module without one.
        Raises SamplerOutputError for output that is not a (B, dof) tensor of finite values.
        """
        torch = _torch()
        encoder = None
        if not encoder_dropout:
            encoder = self.module.encoder if self.has_obstacle_encoder else None
            if encoder is None:
                raise ValueError(f"encoder_dropout: the {self.metadata.planner} sampler has no obstacle encoder "
                                 "(no `encoder` submodule); expected True")
        inputs = [torch.from_numpy(np.ascontiguousarray(a, dtype=np.float32))
                  for a in (node_features, q, q_target, obstacles)]
        inputs.append(torch.from_numpy(np.ascontiguousarray(obstacle_mask, dtype=np.bool_)))
        if self.device.type != "cpu":
            inputs = [t.to(self.device) for t in inputs]
        want = tuple(inputs[1].shape)
        with torch.no_grad():
            if seed is None and encoder is None:
                out = self.module(*inputs)
            else:
                # The CPU default generator only (torch.manual_seed would also seed every
                # accelerator and costs ~100x more); its state and the encoder's flag are
                # restored afterwards, under the one lock.
                generator = torch.default_generator
                with _TORCH_RNG_LOCK:
                    state = generator.get_state()
                    training = encoder.training if encoder is not None else False
                    try:
                        if seed is not None:
                            generator.manual_seed(int(seed))
                        if encoder is not None:
                            encoder.train(False)
                        out = self.module(*inputs)
                    finally:
                        if encoder is not None:
                            encoder.train(training)
                        generator.set_state(state)
        if not isinstance(out, torch.Tensor):
            raise SamplerOutputError(f"sampler output: expected a tensor of shape {want}, got "
                                     f"{type(out).__name__}", _core.SamplerErrorKind.BadShape)
        if tuple(out.shape) != want:
            raise SamplerOutputError(f"sampler output: expected shape {want}, got {tuple(out.shape)}",
                                     _core.SamplerErrorKind.BadShape)
        if not out.is_floating_point():
            raise SamplerOutputError(f"sampler output: expected a float tensor, got {out.dtype}",
                                     _core.SamplerErrorKind.BadShape)
        result = out.detach().to("cpu", torch.float32).numpy()
        if not np.isfinite(result).all():
            raise SamplerOutputError("sampler output: non-finite values (NaN or inf)",
                                     _core.SamplerErrorKind.NonFinite)
        return result

    def __repr__(self) -> str:
        where = str(self.path) if self.path else "<module>"
        return f"<TorchSampler {self.metadata.planner} ({self.metadata.feature_kind}) {where}>"


_CACHE: dict[tuple[str, int, int, str], TorchSampler] = {}
_CACHE_LOCK = threading.Lock()


def default_model_path(planner: str) -> Path:
    """The shipped sampler of neural ``planner`` (``simpnet.planners.find_model``: for
    "simpnet" the general model). Raises FileNotFoundError when none is there."""
    path = planners.find_model(planner)
    if path is None:
        looked = ", ".join(str(d) for d in planners.MODEL_DIRS)
        raise FileNotFoundError(
            f"model: no shipped model for planner {planner!r} (looked in {looked}); pass "
            "model=<path to a sampler file> (simpnet export writes one)")
    return path


def _model_file(model: str | os.PathLike | None, planner: str) -> Path:
    """The sampler file ``model`` names, or the planner's shipped one for None."""
    return default_model_path(planner) if model is None else Path(model)


def _cached(cache: dict, path: Path, variant: str, load: Callable[[], Any], missing: str,
            hint: str = "") -> Any:
    """``load()`` once per (file, its mtime and size, ``variant``), under one lock: a changed
    file is loaded again. FileNotFoundError saying ``missing`` (and ``hint``) when the file is
    not there."""
    try:
        st = path.stat()
    except FileNotFoundError:
        raise FileNotFoundError(f"model: {missing} at {str(path)!r}{hint}") from None
    key = (str(path.resolve()), st.st_mtime_ns, st.st_size, variant)
    with _CACHE_LOCK:
        if key not in cache:
            cache[key] = load()
        return cache[key]


_DECLARED_CACHE: dict[tuple[str, int, int, str], dict[str, Any]] = {}


def declared_metadata(path: str | os.PathLike) -> dict[str, Any]:
    """The simpnet.json object sampler file ``path`` declares, read from the archive without
    torch and unchecked ({} when the file is missing or unreadable: loading it reports that),
    once per file version."""
    def read() -> dict[str, Any]:
        import zipfile  # noqa: PLC0415

        try:
            with zipfile.ZipFile(path) as archive:
                member = next((n for n in archive.namelist() if n.endswith("/extra/" + METADATA_FILE)), None)
                data = json.loads(archive.read(member)) if member else {}
        except (OSError, ValueError, zipfile.BadZipFile, RecursionError):
            return {}
        return data if isinstance(data, dict) else {}

    try:
        return _cached(_DECLARED_CACHE, Path(path), "", read, "no sampler file")
    except FileNotFoundError:
        return {}


def load_sampler(model: str | os.PathLike | None, planner: str = "simpnet",
                 device: str = "cpu") -> TorchSampler:
    """A TorchSampler for a file (None: the planner's shipped model), loaded once per file and
    device and cached (thread-safe; a changed file is reloaded)."""
    path = _model_file(model, planner)
    return _cached(_CACHE, path, str(device), lambda: TorchSampler(path, device), "no sampler file")


#: Suffix of the native engine's file beside a TorchScript sampler file (docs/native_format.md).
NATIVE_SUFFIX = ".simpnet"


def native_path(path: str | os.PathLike) -> Path:
    """The native file that goes with sampler file ``path`` (``x.pt`` -> ``x.simpnet``)."""
    return Path(path).with_suffix(NATIVE_SUFFIX)


#: Sampler backends of plan_neural: the core's native engine (the .simpnet file beside the
#: TorchScript file; no Python, no GIL) and the TorchScript module called back from C++.
BACKENDS = ("native", "torchscript")
_NATIVE_CACHE: dict[tuple[str, int, int, str], _core.NativeSampler] = {}


def load_native(model: str | os.PathLike | None, planner: str = "simpnet") -> _core.NativeSampler:
    """The native sampler that goes with sampler file ``model`` (None: the planner's shipped
    model): ``<model>.simpnet`` beside it, loaded once and cached (a changed file is reloaded).
    FileNotFoundError when there is none."""
    path = native_path(_model_file(model, planner))
    return _cached(_NATIVE_CACHE, path, "", lambda: _core.NativeSampler(str(path)),
                   "no native sampler file", " (simpnet native MODEL.pt writes it)")


def _backend_for(model: Any, planner: str, backend: str | None) -> str:
    if backend is not None and backend not in BACKENDS:
        raise ValueError(f"backend: expected one of {BACKENDS} or None, got {backend!r}")
    if isinstance(model, TorchSampler):
        if backend == "native":
            raise ValueError("backend: 'native' needs a sampler file, not a TorchSampler")
        return "torchscript"
    if backend is not None:
        return backend
    try:
        path = _model_file(model, planner)
    except FileNotFoundError:
        return "torchscript"  # let load_sampler report the missing model
    return "native" if native_path(path).is_file() else "torchscript"


#: Proposals per network call that ``simpnet.plan`` asks a neural planner's sampler for when the
#: caller does not say (``_core.NeuralPlannerOptions`` keeps 1, the paper's algorithm). Measured:
#: README "proposals" (``bench/bench_proposals.py``: k = 4 solved more, faster, than 1, 2 and 8).
DEFAULT_PROPOSALS = 4
#: Dropout in the sampler's obstacle encoder that ``simpnet.plan`` asks for when the caller does not
#: say and the sampler has an encoder (``_core.NeuralPlannerOptions`` keeps True, the paper's
#: sampler; KG-Planner has no encoder and keeps True). Measured: README "encoder dropout"
#: (``bench/bench_anytime.py --encoder-dropout``: the same queries solved, each network call about
#: half the time, the encoder computed once per plan).
DEFAULT_ENCODER_DROPOUT = False
#: Corner-cutting halvings (``_core.cut_corners``) that ``simpnet.plan`` asks a neural planner for
#: when the caller does not say (``_core.NeuralPlannerOptions`` keeps 0, the paper's algorithm).
#: Measured: README "corner cutting" (``bench/bench_anytime.py --corner-cuts``).
DEFAULT_CORNER_CUTS = 3
#: Rounds of OMPL's shortcutting on the sphere cover (``_core.shortcut_path``) that ``simpnet.plan``
#: asks a neural planner for when the caller does not say (``_core.NeuralPlannerOptions`` keeps 0,
#: the paper's algorithm). Measured: README "shortcutting" (``bench/bench_anytime.py
#: --shortcut-rounds``, chosen on the seen workspaces: the first round gave most of the gain, later
#: ones more time than cost).
DEFAULT_SHORTCUT_ROUNDS = 1
#: SPEC's (SIMPNet's) neural replanning rounds, ``_core.NeuralPlannerOptions``' default.
SPEC_REPLAN_ATTEMPTS = _core.NeuralPlannerOptions().replan_attempts
#: MPNet's replanning budget: its public planning code stops after 11 neural replanning rounds
#: (``MAX_NEURAL_REPLAN = 11``, with SPEC's step schedule).
MPNET_REPLAN_ROUNDS = 11
#: Replanning rounds that ``simpnet.plan`` asks a neural planner for when the caller does not say:
#: MPNet's 11, not SPEC's 5 (rounds past SPEC's five resolutions use its last). Measured: the
#: evaluation's ``simpnet-11-rounds`` (docs/results.md Table III: 90 % at 7 obstacles against the
#: paper mode's 78 %, at about the same median time) and README "Replanning rounds".
DEFAULT_REPLAN_ATTEMPTS = MPNET_REPLAN_ROUNDS


def plan_neural(checker: _core.CollisionChecker, start: Any, goal: Any, planner: str = "simpnet",
                model: str | os.PathLike | TorchSampler | None = None, time_limit: float = 5.0,
                seed: int | None = None, obstacles: Any = None, backend: str | None = None,
                **options: Any) -> _core.PlanResult:
    """Plans with a neural planner: MPNet's bidirectional loop, lazy states contraction, the
    full-path check and replanning (SPEC.md section 5), in C++, asking a TorchScript sampler.

    ``planner``: a neural name of ``simpnet.planners.REGISTRY``. ``model``: a sampler file, a
    TorchSampler, or None for the planner's shipped model (FileNotFoundError when there is none).
    The model's metadata must match the planner, its feature kind and the robot's dof (ValueError
    otherwise). ``obstacles``: the (n, 6) boxes [cx, cy, cz, L, W, H] the network sees; None =
    every obstacle of the checker's scene, which must then all be axis-aligned boxes (the
    network reads nothing else). Collision checking always uses the whole scene. ``backend``:
    "native" (the core's engine on the ``.simpnet`` file beside the model; the whole plan runs
    without the GIL), "torchscript" (the TorchScript module called back from C++), or None:
    native when that file exists, else torchscript. ``options``
    are fields of ``_core.NeuralPlannerOptions`` (defaults and ranges there): max_steps,
    resolution, replan_attempts (default here :data:`DEFAULT_REPLAN_ATTEMPTS`, 11), replan_resolutions, try_direct, checked_steps, fallback, fallback_time,
    fallback_after, verify_resolution, simplify, simplify_fallback, corner_cuts (default here
    :data:`DEFAULT_CORNER_CUTS`, 3), shortcut_rounds (default here :data:`DEFAULT_SHORTCUT_ROUNDS`, 1), proposals (default here :data:`DEFAULT_PROPOSALS`, 4),
    encoder_dropout (default here :data:`DEFAULT_ENCODER_DROPOUT`, False, where the sampler has an
    obstacle encoder; else True, and False a ValueError: KG-Planner and modules without an
    ``encoder`` submodule), anytime. An
    unknown option or a bad value is a ValueError naming it.

    A sampler failure (exception, NaN, wrong shape) gives status "failed" with
    stats["sampler_error"] set (``_core.SamplerErrorKind``), the reason in ``result.message``,
    also logged on the "simpnet.neural" logger at WARNING level.
    """
    spec = planners.spec(planner, ("neural",))
    if not isinstance(checker, _core.CollisionChecker):
        raise ValueError(f"checker: expected a CollisionChecker, got {type(checker).__name__}")
    if not (model is None or isinstance(model, (str, os.PathLike, TorchSampler))):
        raise ValueError(f"model: expected a sampler file path, a TorchSampler or None, got "
                         f"{type(model).__name__}")
    config = _core.NeuralPlannerOptions(time_limit=time_limit, seed=seed,
                                        **{"proposals": DEFAULT_PROPOSALS, "corner_cuts": DEFAULT_CORNER_CUTS,
                                           "shortcut_rounds": DEFAULT_SHORTCUT_ROUNDS,
                                           "encoder_dropout": DEFAULT_ENCODER_DROPOUT,
                                           "replan_attempts": DEFAULT_REPLAN_ATTEMPTS, **options})
    config.obstacles = obstacles if obstacles is not None else box_rows(
        checker.scene, argument="obstacles", hint="; pass obstacles=(n, 6) boxes [cx, cy, cz, L, W, H] to say what it sees")
    if _backend_for(model, planner, backend) == "native":
        native = load_native(model, planner)
        # The native file has no URDF hash; the sampler file it was made from declares it.
        meta = SamplerMetadata(planner=native.planner, feature_kind=native.feature_kind, dof=native.dof,
                               robot=native.robot, obstacle_encoder=native.obstacle_encoder,
                               max_obstacles=native.max_obstacles,
                               robot_sha256=declared_metadata(_model_file(model, planner)).get(
                                   "robot_sha256", ""))
        sampler: Any = native
        where = f"model {model}" if model is not None else "model"
    else:
        sampler = model if isinstance(model, TorchSampler) else load_sampler(model, planner)
        meta = sampler.metadata
        where = f"model {sampler.path}" if sampler.path else "model"
    if meta.planner != planner:
        raise ValueError(f"{where}: is a {meta.planner!r} sampler, not {planner!r}")
    if meta.feature_kind != spec.feature_kind:
        raise ValueError(f"{where}: reads {meta.feature_kind!r} node features; planner {planner!r} "
                         f"computes {spec.feature_kind!r}")
    check_robot({"name": meta.robot, "dof": meta.dof, "urdf_sha256": meta.robot_sha256},
                checker.robot, where)
    if not config.encoder_dropout and not sampler.has_obstacle_encoder:
        if "encoder_dropout" in options:
            raise ValueError(f"encoder_dropout: the {planner} sampler ({where}) has no obstacle encoder "
                             "(KG-Planner reads its boxes as graph nodes); expected True")
        config.encoder_dropout = True  # the default asks only where there is an encoder
    result = _core.plan_neural(checker, start, goal, sampler, config, feature_kind=meta.feature_kind,
                               max_obstacles=meta.max_obstacles)
    if result.message:
        logger.warning("planner %r: %s", planner, result.message)
    return result
