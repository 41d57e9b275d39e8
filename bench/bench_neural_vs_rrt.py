"""Pure SIMPNet (native and TorchScript backends) vs RRTConnect on the paper suite's unseen
complex queries, same checker, same resolution (0.01 rad), interleaved per query; on each
collision backend given (default: spheres and fcl, side by side), with the share of the neural
plan's time spent in the sampler (the rest is collision checking and the planner's own steps)."""
import argparse, json, os
import numpy as np
import simpnet
from simpnet import workspaces
from simpnet._validate import COLLISION_BACKENDS
from simpnet.eval import load_suite
from simpnet.neural import replan_resolutions_for

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--queries", type=int, default=50)
parser.add_argument("--checkers", nargs="+", default=["spheres", "fcl"], choices=COLLISION_BACKENDS)
parser.add_argument("--out", default="bench_neural_vs_rrt.json")
args = parser.parse_args()
n = args.queries
env = load_suite("paper").environment("complex-unseen")
scene = env.query_set.scene
checkers = {b: simpnet.CollisionChecker(simpnet.Robot.ur5e(), scene, b) for b in args.checkers}
seen = workspaces.network_boxes(scene)
model = str(simpnet.planners.find_model("simpnet", "complex"))
neural = dict(resolution=0.01, replan_resolutions=replan_resolutions_for(0.01), obstacles=seen, model=model)
names = ("simpnet-native", "simpnet-torchscript", "rrt-connect")
runs = {(b, name): [] for b in checkers for name in names}
for q in range(n):
    start, goal = env.query_set.queries[q]
    for (b, name), rs in runs.items():
        checker = checkers[b]
        if name == "rrt-connect":
            r = simpnet.plan(start, goal, checker, "rrt-connect", time_limit=5.0, seed=q, resolution=0.01)
        else:
            r = simpnet.plan(start, goal, checker, "simpnet", time_limit=5.0, seed=q,
                             backend=name.split("-")[1], **neural)
        rs.append((r.success and checkers["fcl" if "fcl" in checkers else b].check_path(r.path, 0.01),
                   r.planning_time, r.cost, bool(env.query_set.hard[q]), r.stats.get("sampler_time")))
out = {"queries": n, "load_average": os.getloadavg(), "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
       "results": {}}
for (b, name), rs in runs.items():
    t = np.array([x[1] for x in rs]); hard = [x for x in rs if x[3]]
    entry = {"checker": b, "planner": name, "queries": len(rs), "solved": float(np.mean([x[0] for x in rs])),
             "median_time_s": float(np.median(t)), "mean_time_s": float(t.mean()),
             "hard_queries": len(hard), "hard_solved": float(np.mean([x[0] for x in hard])) if hard else None,
             "hard_median_time_s": float(np.median([x[1] for x in hard])) if hard else None}
    if rs[0][4] is not None:
        entry["sampler_share"] = float(sum(x[4] for x in rs) / max(t.sum(), 1e-12))
    out["results"][f"{name}/{b}"] = entry
for b in checkers:
    rrt = out["results"][f"rrt-connect/{b}"]["median_time_s"]
    out["results"][f"simpnet-native/{b}"]["median_vs_rrt_connect"] = \
        out["results"][f"simpnet-native/{b}"]["median_time_s"] / rrt
print(json.dumps(out, indent=1))
with open(args.out, "w") as f:
    json.dump(out, f, indent=1)
