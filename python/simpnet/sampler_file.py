"""The sampler file (docs/sampler_contract.md): a TorchScript archive with its ``simpnet.json``
metadata (:class:`SamplerMetadata`), written by :func:`save_sampler` and checked before torch
reads it. torch is imported only when a file is written or loaded."""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Callable

from simpnet import _core, planners

#: Name of the metadata entry in the TorchScript archive (``_extra_files``).
METADATA_FILE = "simpnet.json"
#: Name of the provenance entry ``simpnet export`` adds beside it (simpnet.learn.export).
TRAINING_FILE = "training.json"
SAMPLER_FORMAT = "simpnet.sampler"
SAMPLER_VERSION = 1


class SamplerOutputError(ValueError):
    """A sampler's output is unusable. ``sampler_error`` (a ``_core.SamplerErrorKind``) is what
    the C++ planner records in stats["sampler_error"] (it reads this attribute)."""

    def __init__(self, message: str, sampler_error: Any):
        super().__init__(message)
        self.sampler_error = _core.SamplerErrorKind(int(sampler_error))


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
    #: sha256 of the robot's URDF file (simpnet.robot_spec); "" = not recorded (the robot is
    #: then matched by name and joint count only).
    robot_sha256: str = ""

    def __post_init__(self) -> None:
        planners.spec(self.planner, ("neural",), "metadata['planner']")
        if self.feature_kind not in ("full", "relaxed", "none"):
            raise ValueError("metadata['feature_kind']: expected 'full', 'relaxed' or 'none', "
                             f"got {self.feature_kind!r}")
        # Sizes are bounded before anything is sized by them (a 2 KB file must not ask for GBs).
        for name, low, high in (("dof", 1, _core.MAX_SAMPLER_DOF),
                                ("max_obstacles", 0, _core.MAX_SAMPLER_OBSTACLES)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
                raise ValueError(f"metadata[{name!r}]: expected an integer in [{low}, {high}], "
                                 f"got {value!r}")
        for name in ("robot", "obstacle_encoder", "robot_sha256"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"metadata[{name!r}]: expected a string")
        sha = self.robot_sha256
        if sha and (len(sha) != 64 or any(c not in "0123456789abcdef" for c in sha)):
            raise ValueError(f"metadata['robot_sha256']: expected 64 hex digits or '', got {sha[:80]!r}")

    def to_dict(self) -> dict[str, Any]:
        d = {"format": SAMPLER_FORMAT, "version": SAMPLER_VERSION, **asdict(self)}
        if not self.robot_sha256:  # files without a hash stay as they were written before it
            del d["robot_sha256"]
        return d

    @classmethod
    def from_dict(cls, data: Any, source: str = "metadata") -> "SamplerMetadata":
        if not isinstance(data, dict):
            raise ValueError(f"{source}: expected a JSON object, got {type(data).__name__}")
        if data.get("format", SAMPLER_FORMAT) != SAMPLER_FORMAT:
            raise ValueError(f"{source}: expected format {SAMPLER_FORMAT!r}, got {data.get('format')!r}")
        if data.get("version", SAMPLER_VERSION) != SAMPLER_VERSION:
            raise ValueError(f"{source}: unsupported sampler version {data.get('version')!r} "
                             f"(expected {SAMPLER_VERSION})")
        fields = {"planner", "feature_kind", "dof", "robot", "obstacle_encoder", "max_obstacles",
                  "robot_sha256"}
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


def jit_quietly(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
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
        module = jit_quietly(torch.jit.script, module)
    path = Path(path)
    extra = {METADATA_FILE: json.dumps(metadata.to_dict(), sort_keys=True)}
    jit_quietly(torch.jit.save, module, str(path), _extra_files=extra)
    return path
