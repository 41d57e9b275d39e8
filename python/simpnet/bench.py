"""``simpnet bench``: end-to-end planner benchmark (time, success, cost, checks, peak memory).

Plans the same seeded queries in unseen workspaces with each planner in this process and
writes one JSON: per planner and family the planning-time mean/median/p90, success, cost and
collision checks, plus the process's peak RSS (torch loaded when a neural planner ran), the
run count, the machine and the git commit.
"""

from __future__ import annotations

import json
import platform
import resource
import subprocess
import time
from pathlib import Path
from typing import Sequence

import numpy as np

import simpnet
from simpnet import workspaces


def _commit() -> str | None:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True, cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def run_bench(planners: Sequence[str] = ("simpnet", "rrt-connect"),
              families: Sequence[str] = ("simple", "complex"), queries: int = 20,
              workspace_seeds: Sequence[int] = (1000, 1001), time_limit: float = 5.0,
              resolution: float = 0.05, out: str | Path | None = "bench_planners.json") -> dict:
    robot = simpnet.Robot.ur5e()
    report = {"format": "simpnet.bench", "version": 1, "commit": _commit(),
              "machine": platform.machine(), "processor": platform.processor(),
              "python": platform.python_version(), "simpnet": simpnet.__version__,
              "queries_per_workspace": queries, "workspace_seeds": list(workspace_seeds),
              "time_limit": time_limit, "resolution": resolution, "results": []}
    for family in families:
        problems = []
        for seed in workspace_seeds:
            scene = workspaces.generate(family, seed)
            checker = simpnet.CollisionChecker(robot, scene)
            for start, goal in workspaces.sample_queries(robot, scene, queries, seed=seed, checker=checker):
                problems.append((checker, start, goal, workspaces.is_hard(checker, start, goal, resolution)))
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
            print(json.dumps(report["results"][-1]), flush=True)
    report["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        Path(out).write_text(json.dumps(report, indent=1) + "\n")
    return report
