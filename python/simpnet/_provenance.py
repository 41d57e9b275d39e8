"""Provenance written into results, benchmarks and models: the git commit, file digests, the
machine's CPU, and the seeds derived from a run's identity."""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
from pathlib import Path

__all__ = ["cpu_name", "git_commit", "seed_hash", "sha256_file"]


#: Top-level folders whose changes do not make a checkout "+dirty": the outputs the project's
#: commands rewrite (evaluation results) and the prose, neither an input to what is measured.
#: So a second evaluation run after a first one (which rewrites tracked results) is still clean.
NOT_INPUTS = ("results", "docs")


def git_commit(short: bool = False, where: str | os.PathLike | None = None) -> str | None:
    """HEAD of the repository this package lives in (or ``where``; abbreviated with ``short``),
    "+dirty" appended for local changes to tracked files outside :data:`NOT_INPUTS`; None when
    git or the repository is absent."""
    here = Path(where) if where is not None else Path(__file__).resolve().parent
    rev = ["git", "rev-parse", *(["--short"] if short else []), "HEAD"]
    status = ["git", "status", "--porcelain", "--untracked-files=no", "--", ":/",
              *(f":(top,exclude){folder}" for folder in NOT_INPUTS)]
    try:
        commit = subprocess.run(rev, cwd=here, capture_output=True, text=True, timeout=10,
                                check=True).stdout.strip()
        dirty = subprocess.run(status, cwd=here, capture_output=True, text=True, timeout=10,
                               check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return commit + ("+dirty" if dirty else "") if commit else None


def sha256_file(path: str | os.PathLike) -> str:
    """Hex sha256 of the file's bytes, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def seed_hash(*parts: object) -> int:
    """A 32-bit seed from a run's identity: the first 4 bytes (little-endian) of the sha256 of
    the parts joined by "/", so seeds depend on what is run, never on scheduling."""
    text = "/".join(str(p) for p in parts)
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "little")


def cpu_name() -> str:
    """The CPU model ("model name" of /proc/cpuinfo), else ``platform.processor()``."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"
