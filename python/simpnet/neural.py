"""The neural planners (SPEC.md section 5) with TorchScript samplers.

The bidirectional loop, contraction, checking and replanning run in C++
(``simpnet._core.plan_neural``) with the GIL released; the C++ planner calls back into a
:class:`TorchSampler` (holding the GIL only for that call) for each batch of proposals. The
file format and the tensor contract are in ``docs/sampler_contract.md``:

* a TorchScript file written by ``torch.jit.save`` whose ``forward(node_features [B, dof, F]
  f32, q [B, dof] f32, q_target [B, dof] f32, obstacles [B, n_obs, 6] f32, obstacle_mask
  [B, n_obs] bool) -> [B, dof] f32`` returns the next configuration in radians;
* its metadata as the extra file ``simpnet.json`` inside the archive (:class:`SamplerMetadata`).

torch is imported only when a sampler is loaded, so ``import simpnet`` stays light.
"""

from __future__ import annotations

import json
import logging
import math
import os
import threading
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from simpnet import _core

__all__ = [
    "METADATA_FILE",
    "NEURAL_PLANNERS",
    "NEURAL_OPTIONS",
    "SAMPLER_ERRORS",
    "SamplerMetadata",
    "SamplerOutputError",
    "TorchSampler",
    "default_model_path",
    "replan_resolutions_for",
    "load_sampler",
    "plan_neural",
    "save_sampler",
]

logger = logging.getLogger("simpnet.neural")

#: Name of the metadata entry in the TorchScript archive (``_extra_files``).
METADATA_FILE = "simpnet.json"
SAMPLER_FORMAT = "simpnet.sampler"
SAMPLER_VERSION = 1
#: Planner name -> the node features its sampler reads (simpnet._core.node_features kinds).
NEURAL_PLANNERS = {"simpnet": "full", "simpnet-relaxedfk": "relaxed", "mpnet": "none",
                   "kg-planner": "none"}
#: stats["sampler_error"] codes: what went wrong with the sampler (0 = nothing).
SAMPLER_ERRORS = {1: "the sampler raised an exception", 2: "non-finite output (NaN or inf)",
                  3: "output of the wrong shape or type"}
#: Options of plan_neural beyond time_limit and seed, with their defaults (SPEC.md section 5).
NEURAL_OPTIONS: dict[str, Any] = {
    "max_steps": 300,
    "resolution": 0.05,
    "replan_attempts": 5,
    "replan_resolutions": (0.04, 0.04, 0.03, 0.02, 0.02),
    "try_direct": True,
    "fallback": False,
    "fallback_time": 1.0,
    "proposals": 1,
    "obstacles": None,
}


def replan_resolutions_for(resolution: float) -> list[float]:
    """SPEC's replanning schedule (0.04, 0.04, 0.03, 0.02, 0.02 at resolution 0.05) scaled to
    another collision-check ``resolution``: the plan_neural option for planning at it."""
    base = NEURAL_OPTIONS["resolution"]
    return [r * resolution / base for r in NEURAL_OPTIONS["replan_resolutions"]]


# Every TorchSampler call seeds torch's global CPU generator (TorchScript dropout draws from it)
# and restores it afterwards; one lock makes seed + forward atomic across threads and samplers.
_TORCH_RNG_LOCK = threading.Lock()


class SamplerOutputError(ValueError):
    """A sampler's output is unusable. ``sampler_error`` is the SAMPLER_ERRORS code the C++
    planner records in stats["sampler_error"] (it reads this attribute)."""

    def __init__(self, message: str, sampler_error: int):
        super().__init__(message)
        self.sampler_error = sampler_error


@dataclass(frozen=True)
class SamplerMetadata:
    """What a sampler file declares about itself (the ``simpnet.json`` extra file).

    ``max_obstacles`` is the number of box slots the module expects (the planner pads with zero
    boxes, mask False); 0 means any number (exactly the scene's boxes are passed).
    """

    planner: str
    feature_kind: str
    dof: int
    robot: str = ""
    obstacle_encoder: str = ""
    max_obstacles: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.planner, str) or self.planner not in NEURAL_PLANNERS:
            raise ValueError(f"metadata['planner']: expected one of {sorted(NEURAL_PLANNERS)}, "
                             f"got {self.planner!r}")
        if self.feature_kind not in ("full", "relaxed", "none"):
            raise ValueError("metadata['feature_kind']: expected 'full', 'relaxed' or 'none', "
                             f"got {self.feature_kind!r}")
        for name in ("dof", "max_obstacles"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < (1 if name == "dof" else 0):
                raise ValueError(f"metadata[{name!r}]: expected an integer >= "
                                 f"{1 if name == 'dof' else 0}, got {value!r}")
        for name in ("robot", "obstacle_encoder"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"metadata[{name!r}]: expected a string")

    def to_dict(self) -> dict[str, Any]:
        return {"format": SAMPLER_FORMAT, "version": SAMPLER_VERSION, **asdict(self)}

    @classmethod
    def from_dict(cls, data: Any, source: str = "metadata") -> "SamplerMetadata":
        if not isinstance(data, dict):
            raise ValueError(f"{source}: expected a JSON object, got {type(data).__name__}")
        if data.get("format", SAMPLER_FORMAT) != SAMPLER_FORMAT:
            raise ValueError(f"{source}: expected format {SAMPLER_FORMAT!r}, got {data.get('format')!r}")
        if data.get("version", SAMPLER_VERSION) != SAMPLER_VERSION:
            raise ValueError(f"{source}: unsupported sampler version {data.get('version')!r} "
                             f"(expected {SAMPLER_VERSION})")
        fields = {"planner", "feature_kind", "dof", "robot", "obstacle_encoder", "max_obstacles"}
        missing = {"planner", "feature_kind", "dof"} - data.keys()
        if missing:
            raise ValueError(f"{source}: missing {sorted(missing)}")
        unknown = data.keys() - fields - {"format", "version"}
        if unknown:
            raise ValueError(f"{source}: unknown keys {sorted(unknown)}")
        return cls(**{k: data[k] for k in fields if k in data})


def _torch():
    import torch  # noqa: PLC0415 - lazy: torch is heavy and only samplers need it
    return torch


def _jit_quietly(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """Calls a torch.jit function with torch 2.13's TorchScript DeprecationWarning filtered."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=DeprecationWarning, message=r".*TorchScript.*")
        warnings.filterwarnings("ignore", category=DeprecationWarning, message=r".*torch\.jit.*")
        return fn(*args, **kwargs)


def _check_archive(path: Path) -> None:
    """ValueError unless ``path`` is a sound zip archive (what torch.jit.save writes).

    torch.jit.load trusts the sizes in the zip directory: a few changed bytes in a 2.5 KB file
    made it allocate 2.4 GB before failing (found by fuzz/fuzz_loaders.py model). Python's
    zipfile checks every member's sizes and CRC first, reading in bounded chunks.
    """
    import zipfile  # noqa: PLC0415
    import zlib  # noqa: PLC0415

    where = f"model: {str(path)!r} is not a TorchScript file"
    size = path.stat().st_size
    try:
        with zipfile.ZipFile(path) as archive:
            for info in archive.infolist():
                stored = info.compress_type == zipfile.ZIP_STORED
                if info.compress_size > size or (stored and info.file_size != info.compress_size):
                    raise ValueError(f"{where} (member {info.filename!r} declares "
                                     f"{info.file_size} bytes in a {size}-byte file)")
            bad = archive.testzip()
    except (zipfile.BadZipFile, OSError, EOFError, zlib.error, NotImplementedError, RuntimeError,
            OverflowError, UnicodeDecodeError) as err:
        raise ValueError(f"{where} ({err})") from None
    if bad is not None:
        raise ValueError(f"{where} (member {bad!r} fails its CRC check)")


def save_sampler(module: Any, path: str | os.PathLike, metadata: SamplerMetadata) -> Path:
    """Writes ``module`` (a ScriptModule, or an nn.Module that torch.jit.script accepts) as a
    sampler file: TorchScript with ``metadata`` as the ``simpnet.json`` extra file."""
    torch = _torch()
    if not isinstance(metadata, SamplerMetadata):
        raise ValueError(f"metadata: expected a SamplerMetadata, got {type(metadata).__name__}")
    if not isinstance(module, torch.jit.ScriptModule):
        module = _jit_quietly(torch.jit.script, module)
    path = Path(path)
    extra = {METADATA_FILE: json.dumps(metadata.to_dict(), sort_keys=True)}
    _jit_quietly(torch.jit.save, module, str(path), _extra_files=extra)
    return path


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
                module = _jit_quietly(torch.jit.load, str(self.path), map_location=self.device,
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
    def dof(self) -> int:
        return self.metadata.dof

    @property
    def max_obstacles(self) -> int:
        return self.metadata.max_obstacles

    def __call__(self, node_features: np.ndarray, q: np.ndarray, q_target: np.ndarray,
                 obstacles: np.ndarray, obstacle_mask: np.ndarray, seed: int | None = None) -> np.ndarray:
        """Proposals (B, dof) float32 for float32 inputs of the contract's shapes.

        Raises SamplerOutputError for output that is not a (B, dof) tensor of finite values.
        """
        torch = _torch()
        inputs = [torch.from_numpy(np.ascontiguousarray(a, dtype=np.float32))
                  for a in (node_features, q, q_target, obstacles)]
        inputs.append(torch.from_numpy(np.ascontiguousarray(obstacle_mask, dtype=np.bool_)))
        if self.device.type != "cpu":
            inputs = [t.to(self.device) for t in inputs]
        want = tuple(inputs[1].shape)
        with torch.no_grad():
            if seed is None:
                out = self.module(*inputs)
            else:
                # The CPU default generator only (torch.manual_seed would also seed every
                # accelerator and costs ~100x more); its state is restored afterwards.
                generator = torch.default_generator
                with _TORCH_RNG_LOCK:
                    state = generator.get_state()
                    try:
                        generator.manual_seed(int(seed))
                        out = self.module(*inputs)
                    finally:
                        generator.set_state(state)
        if not isinstance(out, torch.Tensor):
            raise SamplerOutputError(f"sampler output: expected a tensor of shape {want}, got "
                                     f"{type(out).__name__}", 3)
        if tuple(out.shape) != want:
            raise SamplerOutputError(f"sampler output: expected shape {want}, got {tuple(out.shape)}", 3)
        if not out.is_floating_point():
            raise SamplerOutputError(f"sampler output: expected a float tensor, got {out.dtype}", 3)
        result = out.detach().to("cpu", torch.float32).numpy()
        if not np.isfinite(result).all():
            raise SamplerOutputError("sampler output: non-finite values (NaN or inf)", 2)
        return result

    def __repr__(self) -> str:
        where = str(self.path) if self.path else "<module>"
        return f"<TorchSampler {self.metadata.planner} ({self.metadata.feature_kind}) {where}>"


_CACHE: dict[tuple[str, int, int, str], TorchSampler] = {}
_CACHE_LOCK = threading.Lock()


#: Where shipped samplers are looked for: inside the installed package (the wheel carries the
#: repository's models/ there) and, for a source checkout, the repository's models/.
MODEL_DIRS = (Path(__file__).resolve().parent / "models",
              Path(__file__).resolve().parent.parent.parent / "models")


def default_model_path(planner: str) -> Path:
    """The shipped sampler of ``planner``: ``<planner>.pt`` (for "simpnet" the general model,
    trained on both families), else ``<planner>-complex.pt`` (the baselines' complex-family
    model), in :data:`MODEL_DIRS`. Raises FileNotFoundError when none is there."""
    _check_planner(planner)
    names = (f"{planner}.pt", f"{planner}-complex.pt")
    for directory in MODEL_DIRS:
        for name in names:
            if (directory / name).is_file():
                return directory / name
    looked = ", ".join(str(d / n) for d in MODEL_DIRS for n in names)
    raise FileNotFoundError(
        f"model: no shipped model for planner {planner!r} (looked for {looked}); pass "
        "model=<path to a sampler file> (simpnet export writes one)")


def load_sampler(model: str | os.PathLike | None, planner: str = "simpnet",
                 device: str = "cpu") -> TorchSampler:
    """A TorchSampler for a file (None: the planner's shipped model), loaded once per file and
    device and cached (thread-safe; a changed file is reloaded)."""
    path = default_model_path(planner) if model is None else Path(model)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise FileNotFoundError(f"model: no sampler file at {str(path)!r}") from None
    key = (str(path.resolve()), st.st_mtime_ns, st.st_size, str(device))
    with _CACHE_LOCK:
        sampler = _CACHE.get(key)
        if sampler is None:
            sampler = TorchSampler(path, device)
            _CACHE[key] = sampler
        return sampler


def _check_planner(planner: Any) -> None:
    if planner not in NEURAL_PLANNERS:
        raise ValueError(f"planner: expected one of {sorted(NEURAL_PLANNERS)}, got {planner!r}")


def _checked_options(opts: dict[str, Any]) -> dict[str, Any]:
    """Types checked here (ValueError naming the option); ranges are checked in C++."""
    for name in ("max_steps", "replan_attempts", "proposals"):
        v = opts[name]
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise ValueError(f"{name}: expected an integer, got {v!r}")
        opts[name] = int(v)
    for name in ("resolution", "fallback_time"):
        v = opts[name]
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
            raise ValueError(f"{name}: expected a number, got {v!r}")
        opts[name] = float(v)
    for name in ("try_direct", "fallback"):
        if not isinstance(opts[name], (bool, np.bool_)):
            raise ValueError(f"{name}: expected True or False, got {opts[name]!r}")
        opts[name] = bool(opts[name])
    try:
        opts["replan_resolutions"] = [float(r) for r in opts["replan_resolutions"]]
    except (TypeError, ValueError):
        raise ValueError("replan_resolutions: expected a sequence of numbers, got "
                         f"{opts['replan_resolutions']!r}") from None
    return opts


def plan_neural(checker: _core.CollisionChecker, start: Any, goal: Any, planner: str = "simpnet",
                model: str | os.PathLike | TorchSampler | None = None, time_limit: float = 5.0,
                seed: int | None = None, **options: Any) -> _core.PlanResult:
    """Plans with a neural planner: MPNet's bidirectional loop, lazy states contraction, the
    full-path check and replanning (SPEC.md section 5), in C++, asking a TorchScript sampler.

    ``planner``: "simpnet", "simpnet-relaxedfk", "mpnet" or "kg-planner". ``model``: a sampler
    file, a TorchSampler, or None for the planner's shipped model (FileNotFoundError when there
    is none). The model's metadata must match the planner, its feature kind and the robot's dof
    (ValueError otherwise). ``options`` (defaults in NEURAL_OPTIONS): max_steps, resolution,
    replan_attempts, replan_resolutions, try_direct, fallback (OMPL RRTConnect for a pair the
    network cannot join: a search out of steps, and every segment still colliding after the
    last replanning round), fallback_time, proposals (batch k per sampler call), obstacles ((n, 6)
    boxes shown to the network; default simpnet.workspaces.network_boxes(checker.scene), every
    box but the furniture). Unknown options raise ValueError.

    A sampler failure (exception, NaN, wrong shape) gives status "failed" with
    stats["sampler_error"] set (SAMPLER_ERRORS) and logs the reason on the "simpnet.neural"
    logger at WARNING level. Stats: steps, network_calls, samples, replans, direct,
    fallback_used, fallback_calls, sampler_error, sampler_time, collision_checks, motion_checks.
    """
    _check_planner(planner)
    unknown = sorted(set(options) - set(NEURAL_OPTIONS))
    if unknown:
        raise ValueError(f"options: unknown option(s) {unknown} for planner {planner!r}; "
                         f"expected some of {sorted(NEURAL_OPTIONS)}")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))
                             or not 0 <= int(seed) < 2**32):
        raise ValueError(f"seed: expected None or an integer in [0, 2**32), got {seed!r}")
    if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float)) \
            or not math.isfinite(time_limit) or time_limit <= 0:
        raise ValueError(f"time_limit: expected a finite number > 0, got {time_limit!r}")
    if not isinstance(checker, _core.CollisionChecker):
        raise ValueError(f"checker: expected a CollisionChecker, got {type(checker).__name__}")
    sampler = model if isinstance(model, TorchSampler) else load_sampler(model, planner)
    meta = sampler.metadata
    robot = checker.robot
    where = f"model {sampler.path}" if sampler.path else "model"
    if meta.planner != planner:
        raise ValueError(f"{where}: is a {meta.planner!r} sampler, not {planner!r}")
    if meta.feature_kind != NEURAL_PLANNERS[planner]:
        raise ValueError(f"{where}: reads {meta.feature_kind!r} node features; planner {planner!r} "
                         f"computes {NEURAL_PLANNERS[planner]!r}")
    if meta.dof != robot.dof:
        raise ValueError(f"{where}: trained for {meta.dof} joints, the robot has {robot.dof}")
    if meta.robot and meta.robot != robot.name:
        raise ValueError(f"{where}: trained for robot {meta.robot!r}, the checker's robot is {robot.name!r}")
    opts = _checked_options({**NEURAL_OPTIONS, **options})
    if opts["obstacles"] is None:
        from simpnet.workspaces import network_boxes  # noqa: PLC0415 - avoids an import cycle
        opts["obstacles"] = network_boxes(checker.scene)
    result, message = _core.plan_neural(
        checker, start, goal, sampler, feature_kind=meta.feature_kind,
        max_obstacles=meta.max_obstacles, time_limit=float(time_limit),
        seed=None if seed is None else int(seed), **opts)
    if message:
        logger.warning("planner %r: %s", planner, message)
    return result
