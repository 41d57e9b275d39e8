"""Checked steps (``checked_steps=True``) against the paper's lazy search: pure SIMPNet in paper
mode (the evaluation's options, resolutions and sampler backend) on Table III's workspaces, both
settings run on each query in turn with the same seed. Per workspace and setting: % solved of
"all" and of the hard queries, median planning time, network calls."""
import argparse, json
import numpy as np
import simpnet
from simpnet import workspaces
from simpnet.eval import EvalConfig, load_suite
from simpnet.eval.variants import BUDGET_PLANNER, VARIANTS

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--env", action="append", default=[],
                    help="paper-suite environment (repeatable; default Table III's four)")
parser.add_argument("--seeds", type=int, default=3, help="planner seeds per query (query + 1000 x s)")
parser.add_argument("--queries", type=int, default=0, help="at most this many queries per environment (0: all)")
parser.add_argument("--out", default="bench_checked_steps.json")
args = parser.parse_args()
cfg = EvalConfig()
model = str(simpnet.planners.find_model("simpnet", "complex"))
envs = args.env or ["complex-unseen-4obs", "complex-unseen-5obs", "complex-unseen-6obs", "complex-unseen"]
out = {"model": model, "variant": BUDGET_PLANNER, "seeds": args.seeds}
for env_name in envs:
    qs = load_suite("paper").environment(env_name).query_set
    checker = simpnet.CollisionChecker(simpnet.Robot.ur5e(), qs.scene)
    options = dict(VARIANTS[BUDGET_PLANNER].options, resolution=cfg.plan_resolution,
                   replan_resolutions=cfg.replan_resolutions(), obstacles=workspaces.network_boxes(qs.scene),
                   time_limit=cfg.neural_time_limit, model=model)
    queries = np.arange(len(qs))[:args.queries or None]
    runs = {False: [], True: []}
    for s in range(args.seeds):
        for q in queries:
            for checked in (False, True):
                r = simpnet.plan(*qs.queries[q], checker, "simpnet", seed=int(q) + 1000 * s,
                                 checked_steps=checked, **options)
                runs[checked].append((q, r.success, r.planning_time, r.stats["network_calls"]))
    for checked, rs in runs.items():
        q, ok, t, calls = (np.array(c) for c in zip(*rs))
        row = {"solved_all": float(ok[qs.in_all[q]].mean()), "solved_hard": float(ok[qs.hard[q]].mean()),
               "median_ms": 1e3 * float(np.median(t)), "median_ms_hard": 1e3 * float(np.median(t[qs.hard[q]])),
               "mean_network_calls_hard": float(calls[qs.hard[q]].mean()), "plans": len(rs)}
        out[f"{env_name} checked_steps={checked}"] = row
        print(env_name, f"checked_steps={checked}", row, flush=True)
with open(args.out, "w") as f:
    json.dump(out, f, indent=1)
