"""RRTConnect as simpnet.plan runs it (OMPL's simplifier on the solution) and without the
simplifier, on the paper suite's hard complex-unseen queries: median plan time, the simplifier's
time, checks per plan and cost. Run with OMP_NUM_THREADS=1; writes JSON. Compare builds by
running this with each, interleaved (the plans are seeded: the same paths and costs)."""
import argparse
import json
import os
import platform

import numpy as np

import simpnet
from simpnet import _core
from simpnet._provenance import git_commit
from simpnet.eval import load_suite

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--queries", type=int, default=100, help="hard queries of the paper's complex-unseen")
parser.add_argument("--planner", default="rrt-connect")
parser.add_argument("--checker", default="spheres", help="collision backend")
parser.add_argument("--time-limit", type=float, default=5.0)
parser.add_argument("--out", default="bench_classical_plans.json")
args = parser.parse_args()

env = load_suite("paper").environment("complex-unseen")
checker = simpnet.CollisionChecker(simpnet.Robot.ur5e(), env.query_set.scene, args.checker)
queries = np.flatnonzero(env.query_set.hard)[:args.queries]
out = {"commit": git_commit(), "host": platform.node(), "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
       "planner": args.planner, "checker": args.checker, "queries": int(len(queries)), "modes": {}}
for simplify in (True, False):
    rows = []
    for i in queries:
        start, goal = env.query_set.queries[i]
        r = _core.plan_classical(checker, start, goal, planner=args.planner, time_limit=args.time_limit,
                                 seed=int(i), simplify=simplify)
        rows.append((r.success, r.planning_time, r.stats.get("simplify_time", 0.0), r.stats["collision_checks"],
                     r.stats["motion_checks"], r.cost))
    solved = [row for row in rows if row[0]]
    out["modes"]["simplified" if simplify else "raw"] = {
        "solved": len(solved) / len(rows),
        "median_time_ms": 1e3 * float(np.median([row[1] for row in rows])),
        "median_simplify_ms": 1e3 * float(np.median([row[2] for row in rows])),
        "median_state_checks": float(np.median([row[3] for row in rows])),
        "median_motion_checks": float(np.median([row[4] for row in rows])),
        "median_cost": float(np.median([row[5] for row in solved])) if solved else None,
        "total_cost": float(sum(row[5] for row in solved)),
    }
print(json.dumps(out, indent=1))
with open(args.out, "w") as f:
    json.dump(out, f, indent=1)
