"""``simpnet bench``: end-to-end planner benchmark (time, success, cost, checks, peak memory).

Plans the same seeded queries in unseen workspaces with each planner in this process and
writes one JSON: per planner and family the planning-time mean/median/p90, success, cost and
collision checks, plus the process's peak RSS (torch loaded when a neural planner ran), the
run count, the machine and the git commit.
"""

from __future__ import annotations

import json
import logging
import platform
import resource
import time
from pathlib import Path
from typing import Sequence

import numpy as np

import simpnet
from simpnet import workspaces
from simpnet._provenance import cpu_name, git_commit

_log = logging.getLogger("simpnet.bench")


def run_bench(planners: Sequence[str] = ("simpnet", "rrt-connect"),
              families: Sequence[str] = ("simple", "complex"), queries: int = 20,
              workspace_seeds: Sequence[int] = (1000, 1001), time_limit: float = 5.0,
              resolution: float = 0.05, out: str | Path | None = "bench_planners.json",
              checker: str = "spheres") -> dict:
    """Plan ``queries`` seeded queries in each of ``workspace_seeds`` per family with every
    planner, collision checking on backend ``checker`` ("spheres", "cover" or "fcl"); returns the report (written to ``out`` as JSON unless None). Each planner's
    figures are logged (logger "simpnet.bench") as they are done."""
    if isinstance(queries, bool) or not isinstance(queries, int) or queries < 1:
        raise ValueError(f"queries: expected an int >= 1 (queries per workspace), got {queries!r}")
    if not planners or not families or not workspace_seeds:
        raise ValueError("planners, families, workspace_seeds: expected at least one of each")
    robot = simpnet.Robot.ur5e()
    report = {"format": "simpnet.bench", "version": 1, "commit": git_commit(),
              "machine": platform.machine(), "processor": platform.processor(), "cpu": cpu_name(),
              "python": platform.python_version(), "simpnet": simpnet.__version__,
              "queries_per_workspace": queries, "workspace_seeds": list(workspace_seeds),
              "time_limit": time_limit, "resolution": resolution, "checker": checker, "results": []}
    for family in families:
        problems = []
        for seed in workspace_seeds:
            scene = workspaces.generate(family, seed)
            checking = simpnet.CollisionChecker(robot, scene, backend=checker)
            for start, goal in workspaces.sample_queries(robot, scene, queries, seed=seed, checker=checking):
                problems.append((checking, start, goal, workspaces.is_hard(checking, start, goal, resolution)))
        for planner in planners:
            rows = []
            neural = simpnet.planners.spec(planner).neural
            for i, (checker, start, goal, hard) in enumerate(problems):
                # The paper's workspaces: the network sees every box but the furniture.
                seen = {"obstacles": workspaces.network_boxes(checker.scene)} if neural else {}
                wall = time.perf_counter()
                r = simpnet.plan(start, goal, checker, planner=planner, time_limit=time_limit,
                                 seed=i, resolution=resolution, **seen)
                wall = time.perf_counter() - wall
                rows.append((r.success, r.planning_time, wall, r.cost, r.stats.get("collision_checks", 0), hard))
            ok = [row for row in rows if row[0]]
            t = np.array([row[1] for row in rows])
            report["results"].append({
                "planner": planner, "family": family, "runs": len(rows),
                "success": float(np.mean([row[0] for row in rows])),
                "hard_runs": int(sum(row[5] for row in rows)),
                "hard_success": float(np.mean([row[0] for row in rows if row[5]])) if any(row[5] for row in rows) else None,
                "time_mean": float(t.mean()), "time_median": float(np.median(t)),
                "time_p90": float(np.percentile(t, 90)),
                "call_overhead_mean": float(np.mean([row[2] - row[1] for row in rows])),
                "cost_mean": float(np.mean([row[3] for row in ok])) if ok else None,
                "collision_checks_mean": float(np.mean([row[4] for row in rows]))})
            _log.info("%s", json.dumps(report["results"][-1]))
    report["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        Path(out).write_text(json.dumps(report, indent=1) + "\n")
    return report
