"""Atomic file writes: a temporary file in the same folder, fsync, then rename over the target."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable


def atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp_path)`` and move the result onto ``path`` only when it succeeded."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        os.chmod(tmp_path, 0o644)  # mkstemp makes 0600; a saved file should read like any other
        with open(tmp_path, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp_path, path)
    finally:
        tmp_path.unlink(missing_ok=True)


def atomic_write_text(path: Path, text: str) -> None:
    atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def read_json(path: Path, kind: str, argument: str = "path") -> object:
    """The JSON in ``path``: FileNotFoundError when it is missing, ValueError (naming
    ``argument`` and the ``kind`` of file) for bad UTF-8, bad JSON or too deep nesting."""
    import json

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{argument}: no {kind} file at '{path}'")
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (ValueError, RecursionError) as err:  # bad UTF-8 or JSON, too deeply nested
        raise ValueError(f"{argument}: '{path}' is not valid {kind} JSON: {err}") from None


def check_header(data: object, fmt: str, version: int) -> dict:
    """``data`` itself once it is a dict whose "format" is ``fmt`` and "version" is ``version``
    (the header of the project's JSON files); ValueError naming the bad key otherwise."""
    if not isinstance(data, dict):
        raise ValueError(f"data: expected a dict, got {type(data).__name__}")
    if data.get("format") != fmt:
        raise ValueError(f"data['format']: expected {fmt!r}, got {data.get('format')!r}")
    if data.get("version") != version:
        raise ValueError(f"data['version']: unsupported version {data.get('version')!r} "
                         f"(expected {version})")
    return data
