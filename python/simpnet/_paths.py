"""Names read from files (suite, environment, model family, shard) that become file names: one
check, so no such name can place a file outside the folder it is meant for."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

__all__ = ["file_name", "inside"]


def file_name(value: Any, field: str) -> str:
    """``value`` itself when it is usable as one file or folder name: a non-empty str that is
    not "." or "..", holds no path separator ("/", "\\\\"), no NUL or other control character;
    ValueError naming ``field`` otherwise."""
    if (not isinstance(value, str) or value in ("", ".", "..") or "/" in value or "\\" in value
            or any(ord(c) < 32 for c in value) or (os.altsep and os.altsep in value)):
        raise ValueError(f"{field}: expected a plain file name (no '/', '\\', '..' or control "
                         f"characters), got {value!r}")
    return value


def inside(root: str | os.PathLike, name: Any, field: str) -> Path:
    """``root / name`` for a ``name`` that passes :func:`file_name` and whose resolved path
    (symbolic links followed) stays inside ``root``; ValueError naming ``field`` otherwise."""
    root = Path(root)
    path = root / file_name(name, field)
    real_root = root.resolve()
    if real_root not in path.resolve().parents:
        raise ValueError(f"{field}: {name!r} leads outside '{root}'")
    return path
