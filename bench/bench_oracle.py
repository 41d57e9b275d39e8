"""Oracle throughput and path quality: the measurement that sizes `simpnet collect`.

For each iteration budget, plans the same queries (seen workspaces of both families) with the
oracle (RRT* + simplification), and compares the median cost with a long RRT* run on the same
queries. Writes JSON.

    python bench/bench_oracle.py --out bench/results/oracle.json
"""

from __future__ import annotations

import argparse
import json
import subprocess
import time

import numpy as np

import simpnet
from simpnet import _core, workspaces


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--iterations", type=int, nargs="+", default=[300, 1000, 3000])
    ap.add_argument("--queries", type=int, default=10, help="per family")
    ap.add_argument("--reference-time", type=float, default=5.0)
    ap.add_argument("--planner", default="rrt-star")
    ap.add_argument("--out", default="bench/results/oracle.json")
    args = ap.parse_args()

    robot = simpnet.Robot.ur5e()
    problems = []
    for family in ("simple", "complex"):
        scene = workspaces.generate(family, 0)
        checker = simpnet.CollisionChecker(robot, scene)
        for start, goal in workspaces.sample_queries(robot, scene, args.queries, seed=99, checker=checker):
            problems.append((family, checker, start, goal))

    def run(**kw):
        rows = []
        for family, checker, start, goal in problems:
            t = time.perf_counter()
            r = _core.plan_classical(checker, start, goal, seed=1, **kw)
            rows.append({"family": family, "success": r.success, "cost": r.cost if r.success else None,
                         "time": time.perf_counter() - t, "waypoints": len(r.path)})
        return rows

    reference = run(planner="rrt-star", time_limit=args.reference_time, simplify=True)
    report = {"planner": args.planner, "queries": len(problems), "reference_time": args.reference_time,
              "reference_median_cost": float(np.median([r["cost"] for r in reference if r["success"]])),
              "budgets": []}
    for it in args.iterations:
        rows = run(planner=args.planner, time_limit=10.0, simplify=True, max_iterations=it)
        ok = [r for r, ref in zip(rows, reference) if r["success"] and ref["success"]]
        ratio = [r["cost"] / ref["cost"] for r, ref in zip(rows, reference) if r["success"] and ref["success"]]
        entry = {"max_iterations": it,
                 "success_rate": float(np.mean([r["success"] for r in rows])),
                 "mean_time": float(np.mean([r["time"] for r in rows])),
                 "median_time": float(np.median([r["time"] for r in rows])),
                 "paths_per_second_per_core": float(1.0 / np.mean([r["time"] for r in rows])),
                 "median_cost": float(np.median([r["cost"] for r in ok])) if ok else None,
                 "median_cost_ratio_vs_reference": float(np.median(ratio)) if ratio else None,
                 "median_waypoints": float(np.median([r["waypoints"] for r in ok])) if ok else None}
        for fam in ("simple", "complex"):
            fr = [r for r in rows if r["family"] == fam]
            entry[f"{fam}_mean_time"] = float(np.mean([r["time"] for r in fr]))
        report["budgets"].append(entry)
        print(json.dumps(entry))
    try:
        report["commit"] = subprocess.check_output(["git", "rev-parse", "HEAD"], text=True).strip()
    except Exception:
        report["commit"] = None
    from pathlib import Path
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(report, indent=1))
    print(json.dumps({k: v for k, v in report.items() if k != "budgets"}))


if __name__ == "__main__":
    main()
