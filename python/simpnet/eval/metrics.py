"""Metrics of the evaluation (SPEC.md section 6) from run records (``runs.jsonl`` lines).

Per (environment, variant) and per subset: "all" (the environment's uniform sample of
queries, records with ``in_all``; records written before that field existed count as in it) and
"hard" (every query whose direct start-goal segment collides: the sample's hard ones plus those
added after it, so at least ``simpnet.eval.suites.MIN_HARD`` in a shipped suite):

* T: planning time (s) of every run, failures included: mean, std (sample, ddof=1), median;
* C: cost (``path_cost``: the unwrapped joint-space L2 length, SPEC 5.6) of the solved runs: mean,
  std (records written before the cost was unwrapped are rescored from their paths on load:
  ``simpnet.eval.records.load_runs``);
* S: solved runs / runs, in percent. A run is solved when the planner returned a path and the
  evaluator's re-check at the fine resolution passed (``fine_check_failures`` counts the paths
  the planner returned that failed only that re-check);
* collision checks per plan (mean, median), the planner's own counter;
* ``cpu_mean``: CPU seconds of the planning process per run (T far above it: CPU contention).
"""

from __future__ import annotations

from collections import Counter
from typing import Any, Iterable

import numpy as np

from simpnet.eval.variants import VARIANTS

__all__ = ["SUBSETS", "cost_ratios", "in_all", "pool_draws", "summarize", "subset_stats"]

SUBSETS = ("all", "hard")


def in_all(r: dict[str, Any]) -> bool:
    """Whether a record is a run of the environment's uniform sample (the "all" subset)."""
    return bool(r.get("in_all", True))


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def _std(values: list[float]) -> float | None:
    return float(np.std(values, ddof=1)) if len(values) > 1 else (0.0 if values else None)


def _median(values: list[float]) -> float | None:
    return float(np.median(values)) if values else None


def subset_stats(records: list[dict[str, Any]]) -> dict[str, Any]:
    """The metrics of one group of runs (see the module docs)."""
    times = [float(r["planning_time"]) for r in records]
    solved = [r for r in records if r["solved"]]
    costs = [float(r["cost"]) for r in solved]
    checks = [float(r["collision_checks"]) for r in records if r.get("collision_checks") is not None]
    n = len(records)
    return {
        "n": n,
        "solved": len(solved),
        "S": 100.0 * len(solved) / n if n else None,
        "T_mean": _mean(times), "T_std": _std(times), "T_median": _median(times),
        "C_mean": _mean(costs), "C_std": _std(costs),
        "checks_mean": _mean(checks), "checks_median": _median(checks),
        "fine_check_failures": sum(1 for r in records if r["planner_success"] and not r["solved"]),
        "errors": sum(1 for r in records if r["status"] == "error"),
        "statuses": dict(sorted(Counter(r["status"] for r in records).items())),
        "time_limit_mean": _mean([float(r["time_limit"]) for r in records]),
        # CPU seconds of the planning process per run: T well above it means CPU contention.
        "cpu_mean": _mean([float(r["cpu_time"]) for r in records if r.get("cpu_time") is not None]),
    }


def summarize(records: Iterable[dict[str, Any]]) -> dict[str, dict[str, dict[str, dict[str, Any]]]]:
    """environment -> variant -> subset ("all", "hard") -> :func:`subset_stats`."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in records:
        groups.setdefault((r["environment"], r["variant"]), []).append(r)
    out: dict[str, dict[str, dict[str, dict[str, Any]]]] = {}
    for (env, variant), rs in groups.items():
        rs.sort(key=lambda r: r["query"])
        out.setdefault(env, {})[variant] = {
            "all": subset_stats([r for r in rs if in_all(r)]), "hard": subset_stats([r for r in rs if r["hard"]])}
    return out


def pool_draws(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """The records, each reseeded copy's runs (``simpnet.eval.variants.Variant.seed_of``) relabelled
    as runs of the variant it repeats: :func:`summarize` then pools their draws (S and T over all
    of them), :func:`cost_ratios` takes each query's median cost over them."""
    out = []
    for r in records:
        v = VARIANTS.get(r["variant"])
        out.append({**r, "variant": v.seed_of} if v is not None and v.seed_of else r)
    return out


def cost_ratios(records: Iterable[dict[str, Any]], variant: str, reference: str) -> dict[str, dict[str, Any]]:
    """Per environment and subset: the median over queries of ``variant``'s cost / ``reference``'s
    cost, on the queries both solved (the per-query comparison of the same problems), with the
    count and the share at or below 0.8. A variant with several runs of a query (reseeded copies
    pooled by :func:`pool_draws`) counts the median cost of its solved ones."""
    by: dict[tuple[str, int], dict[str, list[dict[str, Any]]]] = {}
    for r in records:
        if r["variant"] in (variant, reference):
            by.setdefault((r["environment"], r["query"]), {}).setdefault(r["variant"], []).append(r)
    ratios: dict[str, dict[str, list[float]]] = {}
    for (env, _), runs in sorted(by.items()):
        a = [float(r["cost"]) for r in runs.get(variant, []) if r["solved"]]
        b = [float(r["cost"]) for r in runs.get(reference, []) if r["solved"] and r["cost"]]
        if not a or not b:
            continue
        first = runs[variant][0]
        for subset, member in (("all", in_all(first)), ("hard", bool(first["hard"]))):
            if member:
                ratios.setdefault(env, {}).setdefault(subset, []).append(float(np.median(a) / np.median(b)))
    return {env: {subset: {"n": len(v), "median": float(np.median(v)),
                           "share_at_most_0.8": float(np.mean(np.asarray(v) <= 0.8))}
                  for subset, v in subsets.items()} for env, subsets in ratios.items()}
