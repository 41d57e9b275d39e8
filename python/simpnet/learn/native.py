"""The native sampler file: a trained sampler's architecture, normalisation and weights for the
core's own float32 engine (``simpnet._core.NativeSampler``, C++ ``simpnet::NativeSampler``),
which needs neither Python nor libtorch to plan. The format is in ``docs/native_format.md``.

``simpnet export`` writes it beside the TorchScript file (same name, suffix ``.simpnet``);
:func:`convert` makes it from an existing TorchScript sampler file (``simpnet native models/*.pt``).
"""

from __future__ import annotations

import json
import struct
import zlib
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from simpnet._atomic import atomic_write
from simpnet.neural import METADATA_FILE, TRAINING_FILE, jit_quietly, native_path
from simpnet.planners import NEURAL_PLANNERS, REGISTRY

MAGIC = b"SIMPNAT\0"
VERSION = 1
#: The architectures the engine runs (planner -> obstacle encoders): every neural planner of
#: the registry.
ARCHITECTURES = {name: REGISTRY[name].obstacle_encoders for name in NEURAL_PLANNERS}


def _string(value: str) -> bytes:
    data = value.encode("utf-8")
    if len(data) > 256:
        raise ValueError(f"native file: string {value[:40]!r}... longer than 256 bytes")
    return struct.pack("<I", len(data)) + data


def encode(state: Mapping[str, Any], metadata: Mapping[str, Any], dropout: float) -> bytes:
    """The bytes of a native file: ``state`` is the module's state_dict (name -> tensor or
    array), ``metadata`` the sampler contract's fields (planner, obstacle_encoder, feature_kind,
    robot, dof, max_obstacles), ``dropout`` the model's nn.Dropout probability."""
    planner = metadata["planner"]
    encoder = metadata.get("obstacle_encoder") or ARCHITECTURES.get(planner, ("",))[0]
    if planner not in ARCHITECTURES or encoder not in ARCHITECTURES[planner]:
        raise ValueError(f"native file: no native engine for planner {planner!r} with obstacle encoder "
                         f"{encoder!r} (expected one of {ARCHITECTURES})")
    if not 0.0 <= float(dropout) < 1.0:
        raise ValueError(f"dropout: expected a probability in [0, 1), got {dropout!r}")
    parts = [MAGIC, struct.pack("<I", VERSION), _string(planner), _string(encoder),
             _string(metadata["feature_kind"]), _string(metadata.get("robot", "")),
             struct.pack("<IIf", int(metadata["dof"]), int(metadata.get("max_obstacles", 0)), float(dropout)),
             struct.pack("<I", len(state))]
    for name, tensor in state.items():
        array = np.ascontiguousarray(tensor.detach().cpu().numpy() if hasattr(tensor, "detach") else tensor,
                                     dtype="<f4")
        parts += [_string(name), struct.pack("<I", array.ndim), struct.pack(f"<{array.ndim}I", *array.shape),
                  array.tobytes()]
    body = b"".join(parts)
    return body + struct.pack("<I", zlib.crc32(body))


def write_native(path: str | Path, state: Mapping[str, Any], metadata: Mapping[str, Any], dropout: float) -> Path:
    """Writes :func:`encode`'s bytes to ``path`` atomically; returns the path."""
    data = encode(state, metadata, dropout)
    path = Path(path)
    atomic_write(path, lambda tmp: Path(tmp).write_bytes(data))
    return path


def convert(model: str | Path, out: str | Path | None = None) -> Path:
    """Writes the native file of TorchScript sampler file ``model`` (default: beside it, suffix
    .simpnet), taking the contract metadata from its simpnet.json and the dropout probability
    from its training.json (files written by ``simpnet export``). Returns the path."""
    import torch  # noqa: PLC0415 - lazy, heavy

    model = Path(model)
    extra = {METADATA_FILE: "", TRAINING_FILE: ""}
    module = jit_quietly(torch.jit.load, str(model), map_location="cpu", _extra_files=extra)
    if not extra[METADATA_FILE]:
        raise ValueError(f"model: {str(model)!r} has no {METADATA_FILE} metadata")
    metadata = json.loads(extra[METADATA_FILE])
    training = json.loads(extra[TRAINING_FILE] or "{}")
    dropout = training.get("dropout", training.get("config", {}).get("model", {}).get("dropout"))
    if dropout is None:
        raise ValueError(f"model: {str(model)!r} declares no dropout probability in {TRAINING_FILE}")
    return write_native(native_path(model) if out is None else out, module.state_dict(), metadata, float(dropout))


def read_native(path: str | Path) -> dict[str, Any]:
    """A native file's header fields and tensors (name -> float32 array), checked as the C++
    loader checks them (ValueError otherwise); for inspection and tests."""
    data = Path(path).read_bytes()
    where = f"model {str(path)!r}"
    if data[:8] != MAGIC:
        raise ValueError(f"{where}: not a native sampler file (wrong magic)")
    if len(data) < 16 or zlib.crc32(data[:-4]) != struct.unpack("<I", data[-4:])[0]:
        raise ValueError(f"{where}: checksum mismatch (truncated or corrupt)")
    pos = 8

    def take(fmt: str) -> tuple:
        nonlocal pos
        size = struct.calcsize(fmt)
        if pos + size > len(data) - 4:
            raise ValueError(f"{where}: truncated")
        pos += size
        return struct.unpack_from(fmt, data, pos - size)

    def string() -> str:
        nonlocal pos
        (n,) = take("<I")
        if n > 256 or pos + n > len(data) - 4:
            raise ValueError(f"{where}: bad string length {n}")
        pos += n
        return data[pos - n:pos].decode("utf-8")

    (version,) = take("<I")
    if version != VERSION:
        raise ValueError(f"{where}: unsupported native format version {version}")
    header = {"version": version, "planner": string(), "obstacle_encoder": string(), "feature_kind": string(),
              "robot": string()}
    header["dof"], header["max_obstacles"], header["dropout"] = take("<IIf")
    (count,) = take("<I")
    tensors: dict[str, np.ndarray] = {}
    for _ in range(count):
        name = string()
        (ndim,) = take("<I")
        shape = take(f"<{ndim}I") if ndim else ()
        n = int(np.prod(shape)) if shape else 1
        if n > (len(data) - 4 - pos) // 4:
            raise ValueError(f"{where}: tensor {name!r} is truncated")
        tensors[name] = np.frombuffer(data, "<f4", n, pos).astype(np.float32).reshape(shape)
        pos += 4 * n
    if pos != len(data) - 4:
        raise ValueError(f"{where}: {len(data) - 4 - pos} unread bytes before the checksum")
    return {**header, "tensors": tensors}
