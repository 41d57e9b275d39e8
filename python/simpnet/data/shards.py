"""Shard files and the manifest of a collected data set.

Layout of a data set directory::

    manifest.json                 settings (the CollectConfig), its hash, one entry per shard
    shards/<family>-ws<seed>-<k>.npz

A shard holds the paths of one workspace: ``waypoints`` (M, dof) float64, all paths
concatenated; ``offsets`` (n + 1,) int64, path i is ``waypoints[offsets[i]:offsets[i + 1]]``;
``queries`` (n, 2, dof) the start/goal pair each path solves; ``attempted`` the number of
queries tried (failures included); ``boxes`` (n_boxes, 6) the network's boxes of the workspace;
``scene`` the workspace as scene JSON; ``meta`` a JSON string (family, workspace seed, shard
index, config hash, format version). Every file is written atomically.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from simpnet._atomic import atomic_write, atomic_write_text
from simpnet._paths import inside

SHARD_VERSION = 1
MANIFEST = "manifest.json"


def shard_name(family: str, workspace_seed: int, index: int) -> str:
    return f"{family}-ws{workspace_seed}-{index:03d}.npz"


def write_shard(path: Path, *, paths: list[np.ndarray], queries: np.ndarray, attempted: int,
                boxes: np.ndarray, scene_json: str, meta: dict[str, Any]) -> str:
    """Write one shard atomically; returns the sha256 of the file."""
    dof = queries.shape[-1]
    offsets = np.zeros(len(paths) + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([len(p) for p in paths])
    waypoints = np.concatenate(paths).astype(np.float64) if paths else np.zeros((0, dof))
    meta = dict(meta, version=SHARD_VERSION)
    arrays = {"waypoints": waypoints, "offsets": offsets,
              "queries": np.asarray(queries, dtype=np.float64).reshape(-1, 2, dof),
              "attempted": np.int64(attempted), "boxes": np.asarray(boxes, dtype=np.float64),
              "scene": np.array(scene_json), "meta": np.array(json.dumps(meta, sort_keys=True))}
    data = _npz_bytes(arrays)
    atomic_write(path, lambda tmp: tmp.write_bytes(data))
    return hashlib.sha256(data).hexdigest()


def _npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    """An .npz (np.load reads it) with fixed zip timestamps, so equal data gives equal bytes
    (np.savez stamps the current time into the archive)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, array in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asanyarray(array), allow_pickle=False)
            archive.writestr(info, member.getvalue())
    return buffer.getvalue()


@dataclass
class Shard:
    paths: list[np.ndarray]
    queries: np.ndarray
    attempted: int
    boxes: np.ndarray
    scene_json: str
    meta: dict[str, Any]


def read_shard(path: str | Path) -> Shard:
    """Load and validate a shard; ValueError naming the file for anything malformed."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"shard: no such file '{path}'")
    try:
        with open(path, "rb") as f, np.load(f, allow_pickle=False) as z:
            waypoints, offsets, queries = z["waypoints"], z["offsets"], z["queries"]
            attempted, boxes = int(z["attempted"]), z["boxes"]
            scene_json, meta = str(z["scene"]), json.loads(str(z["meta"]))
    # TypeError: a non-scalar `attempted`; zlib.error: a corrupt deflate stream; MemoryError: an
    # array header declaring a hostile size; RecursionError: deeply nested meta JSON;
    # NotImplementedError: an unknown zip version or compression method; RuntimeError: an
    # encrypted member; OverflowError: sizes past C limits in the zip or .npy headers.
    except (OSError, KeyError, ValueError, TypeError, zipfile.BadZipFile, EOFError, zlib.error,
            MemoryError, RecursionError, NotImplementedError, RuntimeError, OverflowError) as err:
        raise ValueError(f"shard '{path}': not a readable simpnet shard ({err})") from None
    arrays = (waypoints, offsets, queries, boxes)
    if not all(isinstance(a, np.ndarray) for a in arrays):  # np.load gives bytes for a non-.npy member
        raise ValueError(f"shard '{path}': expected .npy arrays in the archive")
    numeric = all(a.dtype.kind in "fiu" for a in (waypoints, queries, boxes))
    if not numeric or offsets.dtype.kind not in "iu":
        raise ValueError(f"shard '{path}': expected numeric arrays (integer offsets)")
    if not isinstance(meta, dict) or meta.get("version") != SHARD_VERSION:
        raise ValueError(f"shard '{path}': unsupported version {meta.get('version') if isinstance(meta, dict) else meta!r}")
    n = queries.shape[0] if queries.ndim else 0
    if (waypoints.ndim != 2 or offsets.shape != (n + 1,) or offsets[0] != 0
            or offsets[-1] != len(waypoints) or np.any(np.diff(offsets) < 2)
            or queries.ndim != 3 or queries.shape[1:] != (2, waypoints.shape[1])
            or boxes.ndim != 2 or boxes.shape[1] != 6 or attempted < n):
        raise ValueError(f"shard '{path}': inconsistent arrays")
    if not (np.all(np.isfinite(waypoints)) and np.all(np.isfinite(queries))):
        raise ValueError(f"shard '{path}': non-finite values")
    paths = [waypoints[offsets[i]:offsets[i + 1]] for i in range(n)]
    return Shard(paths, queries, attempted, boxes, scene_json, meta)


def load_manifest(root: str | Path) -> dict[str, Any]:
    root = Path(root)
    path = root / MANIFEST
    if not path.is_file():
        raise FileNotFoundError(f"root: no data set at '{root}' (missing {MANIFEST})")
    try:
        manifest = json.loads(path.read_text())
    except (ValueError, RecursionError) as err:  # bad UTF-8 or JSON, too deeply nested
        raise ValueError(f"root: '{path}' is not valid JSON: {err}") from None
    if not isinstance(manifest, dict) or "shards" not in manifest or "config" not in manifest:
        raise ValueError(f"root: '{path}' is not a simpnet data set manifest")
    return manifest


def write_manifest(root: Path, manifest: dict[str, Any]) -> None:
    atomic_write_text(root / MANIFEST, json.dumps(manifest, indent=1, sort_keys=True) + "\n")


@dataclass
class DatasetPaths:
    """The paths of one workspace, as the training loader reads them."""
    family: str
    workspace_seed: int
    boxes: np.ndarray
    paths: list[np.ndarray]


def iter_paths(root: str | Path, families: tuple[str, ...] | None = None) -> Iterator[DatasetPaths]:
    """Yield every shard's paths, in manifest order (deterministic), one shard at a time."""
    root = Path(root)
    manifest = load_manifest(root)
    for i, entry in enumerate(manifest["shards"]):
        if families is not None and entry["family"] not in families:
            continue
        shard = read_shard(inside(root / "shards", entry["file"], f"manifest['shards'][{i}]['file']"))
        yield DatasetPaths(shard.meta["family"], int(shard.meta["workspace_seed"]), shard.boxes,
                           shard.paths)
