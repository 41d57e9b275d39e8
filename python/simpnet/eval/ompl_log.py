"""OMPL benchmark logs of an evaluation: the text format ``ompl::tools::Benchmark`` writes
(``saveResultsToStream``), which ``ompl_benchmark_statistics.py`` turns into the SQLite
database Planner Arena reads.

One experiment per file. Each variant is a "planner"; each run is one query. Run properties:
``time REAL`` (the planner's planning time, s), ``solved BOOLEAN`` (counted success: a path
that passed the evaluator's fine re-check), ``status ENUM`` (OMPL's PlannerStatus names;
our "failed" is "Abort", an evaluator error "Crash"), ``correct solution BOOLEAN`` (the fine
re-check), ``approximate solution BOOLEAN`` (always 0), ``solution length REAL`` (SPEC cost),
``solution segments INTEGER``, ``collision checks INTEGER``, ``motion checks INTEGER``,
``time limit REAL``, ``environment ENUM``, ``query INTEGER``, ``hard BOOLEAN``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Sequence

from simpnet._atomic import atomic_write_text

__all__ = ["OMPL_STATUS", "STATUS_INDEX", "format_log", "write_log"]

#: OMPL 1.5's PlannerStatus::asString, in enum order (the "status" enum of the log).
OMPL_STATUS = ("Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type", "Timeout",
               "Approximate solution", "Exact solution", "Crash", "Abort")
#: Our result status -> index into OMPL_STATUS.
STATUS_INDEX = {"invalid_start": 1, "invalid_goal": 2, "timeout": 4, "solved": 6, "error": 7, "failed": 8}

_PROPERTIES = ("time REAL", "solved BOOLEAN", "status ENUM", "correct solution BOOLEAN",
               "approximate solution BOOLEAN", "solution length REAL", "solution segments INTEGER",
               "collision checks INTEGER", "motion checks INTEGER", "time limit REAL",
               "environment ENUM", "query INTEGER", "hard BOOLEAN")


def _value(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _run_values(r: dict[str, Any], env_index: dict[str, int]) -> list[Any]:
    return [r["planning_time"], r["solved"], STATUS_INDEX.get(r["status"], 0),
            r["valid"] if r["planner_success"] else None, False, r["cost"],
            (r["waypoints"] - 1) if r["planner_success"] else None,
            r.get("collision_checks"), r.get("motion_checks"), r["time_limit"],
            env_index[r["environment"]], r["query"], r["hard"]]


def format_log(experiment: str, records: Sequence[dict[str, Any]], *, variants: Sequence[str],
               environments: Sequence[str], settings: dict[str, dict[str, Any]] | None = None,
               setup: str = "", host: str = "unknown", cpu: str = "", date: str = "",
               seed: int = 0, total_time: float = 0.0, library: str = "SIMPNet",
               version: str = "0.0.0") -> str:
    """The log text of one experiment: ``records`` (run records) grouped by ``variants``.

    ``environments`` lists every environment name (the "environment" enum, in this order);
    ``settings`` maps a variant to its common properties (name TYPE -> value).
    """
    env_index = {name: i for i, name in enumerate(environments)}
    by_variant = {v: [r for r in records if r["variant"] == v] for v in variants}
    by_variant = {v: sorted(rs, key=lambda r: (env_index[r["environment"]], r["query"]))
                  for v, rs in by_variant.items() if rs}
    max_time = max((float(r["time_limit"]) for r in records), default=0.0)
    run_count = max((len(rs) for rs in by_variant.values()), default=0)
    lines = [f"{library} version {version}", f"Experiment {experiment}", "0 experiment properties",
             f"Running on {host}", f"Starting at {date}", "<<<|", setup.rstrip("\n"), "|>>>",
             "<<<|", cpu.rstrip("\n"), "|>>>", f"{seed} is the random seed",
             f"{max_time!r} seconds per run", "0 MB per run", f"{run_count} runs per planner",
             f"{total_time!r} seconds spent to collect the data", "2 enum types",
             "|".join(("status",) + OMPL_STATUS), "|".join(["environment", *environments]),
             f"{len(by_variant)} planners"]
    for variant, rs in by_variant.items():
        common = (settings or {}).get(variant, {})
        lines.append(variant)
        lines.append(f"{len(common)} common properties")
        lines.extend(f"{k} = {_value(v)}" for k, v in sorted(common.items()))
        lines.append(f"{len(_PROPERTIES)} properties for each run")
        lines.extend(_PROPERTIES)
        lines.append(f"{len(rs)} runs")
        for r in rs:
            lines.append("".join(_value(v) + "; " for v in _run_values(r, env_index)))
        lines.append(".")
    return "\n".join(lines) + "\n"


def write_log(path: str | os.PathLike, experiment: str, records: Sequence[dict[str, Any]],
              **kwargs: Any) -> Path:
    """Write :func:`format_log` to ``path`` (atomically); returns the path."""
    path = Path(path)
    atomic_write_text(path, format_log(experiment, records, **kwargs))
    return path
