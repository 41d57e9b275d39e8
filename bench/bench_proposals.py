"""Proposals per network call (K) for pure SIMPNet on the native backend: the paper suite's
unseen complex queries, same seeds and checker for every K."""
import argparse, json
import numpy as np
import simpnet
from simpnet import workspaces
from simpnet.eval import load_suite
from simpnet.neural import replan_resolutions_for

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--queries", type=int, default=60)
parser.add_argument("--k", type=int, action="append", default=[],
                    help="a K to run (repeatable; default 1, 2, 4, 6, 8)")
parser.add_argument("--out", default="bench_proposals.json")
args = parser.parse_args()
n = args.queries
out = {}
for env_name in ("complex-unseen", "complex-seen"):
    env = load_suite("paper").environment(env_name)
    scene = env.query_set.scene
    checker = simpnet.CollisionChecker(simpnet.Robot.ur5e(), scene)
    opts = dict(resolution=0.01, replan_resolutions=replan_resolutions_for(0.01),
                obstacles=workspaces.network_boxes(scene), backend="native",
                model=str(simpnet.planners.find_model("simpnet", "complex")))
    for k in args.k or (1, 2, 4, 6, 8):
        rs = [simpnet.plan(*env.query_set.queries[q], checker, "simpnet", time_limit=5.0, seed=q, proposals=k, **opts)
              for q in range(n)]
        ok = [r.success and checker.check_path(r.path, 0.01) for r in rs]
        t = [r.planning_time for r in rs]
        out[f"{env_name} k={k}"] = {"solved": float(np.mean(ok)), "median_ms": 1e3 * float(np.median(t)),
                                    "mean_ms": 1e3 * float(np.mean(t)),
                                    "cost_mean": float(np.mean([r.cost for r, o in zip(rs, ok) if o])) if any(ok) else None}
        print(env_name, k, out[f"{env_name} k={k}"], flush=True)
with open(args.out, "w") as f:
    json.dump(out, f, indent=1)
