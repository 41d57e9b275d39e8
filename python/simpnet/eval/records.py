"""A run folder's files: ``config.json`` (the header: settings, models, notes, machine) and
``runs.jsonl`` (one JSON line per plan, appended, flushed and fsynced per job), read back
by resume and by the reports. A killed run leaves at most a torn last line, which readers
skip and :func:`drop_torn_tail` cuts before appending.

Every record's ``cost`` is ``path_cost`` as SPEC 5.6 defines it now (unwrapped joint-space L2,
``cost_definition`` = :data:`COST_DEFINITION`). Records written before (their cost wrapped each
joint difference into [-pi, pi)) are rescored from their stored path when read, and marked
``cost_rescored``: the path is what the checker validated, so the new cost is exact.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import IO, Any, Iterable

import numpy as np

from simpnet import _core

__all__ = ["CONFIG_FILE", "COST_DEFINITION", "RUNS_FILE", "RUN_FORMAT", "current_runs", "drop_torn_tail", "load_runs",
           "options_digest", "read_header", "run_key", "signature", "write_records"]

RUNS_FILE = "runs.jsonl"
CONFIG_FILE = "config.json"
RUN_FORMAT = "simpnet.eval.run"
#: What a record's ``cost`` measures (SPEC 5.6: the unwrapped joint-space length).
COST_DEFINITION = "unwrapped-l2"


def rescore(r: dict[str, Any]) -> dict[str, Any]:
    """A record written before ``cost_definition`` existed gets the cost of its stored path
    (``cost_rescored``); a newer record is returned as is."""
    if r.get("cost_definition") is None:
        if r.get("path"):
            r["cost"] = float(_core.path_cost(np.asarray(r["path"], dtype=np.float64)))
            r["cost_rescored"] = True
        r["cost_definition"] = COST_DEFINITION
    return r


def run_key(r: dict[str, Any]) -> tuple[str, int, str]:
    """What a record is a run of: (environment, query, variant)."""
    return (r["environment"], r["query"], r["variant"])


def options_digest(options: dict[str, Any]) -> str:
    """sha256 (16 hex digits) of a job's planner options, canonical JSON: what a run was planned
    with beyond its variant's name (a variant whose options change is another run)."""
    return hashlib.sha256(json.dumps(options, sort_keys=True, allow_nan=False).encode()).hexdigest()[:16]


def signature(r: dict[str, Any]) -> tuple[Any, ...]:
    """What a stored run must match to be reused: variant, planner, model digest, time limit,
    options digest (None in records written before it was recorded, which then run again)."""
    return (r["variant"], r["planner"], r["model_sha"], round(float(r["time_limit"]), 12), r.get("options_sha"))


def write_records(f: IO[str], records: Iterable[dict[str, Any]]) -> None:
    """Append records to an open runs file, then flush and fsync (a job's records land whole)."""
    for r in records:
        f.write(json.dumps(r, allow_nan=False) + "\n")
    f.flush()
    os.fsync(f.fileno())


def load_runs(run_dir: str | os.PathLike) -> list[dict[str, Any]]:
    """The records in ``run_dir/runs.jsonl`` (a torn last line, from a killed run, is skipped;
    old wrapped costs rescored, see :func:`rescore`)."""
    path = Path(run_dir) / RUNS_FILE
    if not path.is_file():
        return []
    records = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            try:
                records.append(rescore(json.loads(line)))
            except json.JSONDecodeError:
                continue
    return records


def current_runs(run_dir: str | os.PathLike) -> list[dict[str, Any]]:
    """The latest record of every (environment, query, variant) in ``run_dir/runs.jsonl``."""
    return list({run_key(r): r for r in load_runs(run_dir)}.values())


def drop_torn_tail(path: Path) -> None:
    """Cut a last line without its newline (a run killed mid-write), so appends start clean."""
    if not path.is_file():
        return
    with open(path, "rb+") as f:
        size = f.seek(0, os.SEEK_END)
        if size == 0:
            return
        f.seek(size - 1)
        if f.read(1) == b"\n":
            return
        keep = 0
        step = 1 << 16
        pos = size
        while pos > 0:  # find the last newline, reading backwards
            start = max(0, pos - step)
            f.seek(start)
            chunk = f.read(pos - start)
            i = chunk.rfind(b"\n")
            if i >= 0:
                keep = start + i + 1
                break
            pos = start
        f.truncate(keep)


def read_header(run_dir: str | os.PathLike) -> dict[str, Any]:
    """``run_dir/config.json``; FileNotFoundError when the folder is not an evaluation folder."""
    path = Path(run_dir) / CONFIG_FILE
    if not path.is_file():
        raise FileNotFoundError(f"run_dir: no {CONFIG_FILE} in '{run_dir}' (not an evaluation folder)")
    return json.loads(path.read_text(encoding="utf-8"))
