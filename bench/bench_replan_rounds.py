"""Replanning rounds (SPEC's 5 against MPNet's 11, simpnet.plan's default) with the library's
other defaults, on the paper suite's complex environments: pure SIMPNet in paper mode (every
query), then the anytime hybrid against RRTConnect (1 s) on the hard queries, interleaved query by
query. Same seeds, checker, resolutions and 0.002 rad re-check as ``simpnet eval``."""
import argparse, json
import numpy as np
import simpnet
from simpnet import workspaces
from simpnet.eval import EvalConfig, load_suite
from simpnet.neural import DEFAULT_REPLAN_ATTEMPTS, SPEC_REPLAN_ATTEMPTS

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--env", action="append", default=[], help="paper-suite environment (repeatable; default complex-unseen)")
parser.add_argument("--repeats", type=int, default=3, help="repeats of the interleaved anytime-hybrid round")
parser.add_argument("--out", default="bench_replan_rounds.json")
args = parser.parse_args()
cfg = EvalConfig()
rounds = (SPEC_REPLAN_ATTEMPTS, DEFAULT_REPLAN_ATTEMPTS)
out = {}
for env_name in args.env or ["complex-unseen"]:
    qs = load_suite("paper").environment(env_name).query_set
    checker = simpnet.CollisionChecker(simpnet.Robot.ur5e(), qs.scene)
    base = dict(resolution=cfg.plan_resolution, replan_resolutions=cfg.replan_resolutions(),
                obstacles=workspaces.network_boxes(qs.scene), time_limit=cfg.neural_time_limit,
                model=str(simpnet.planners.find_model("simpnet", "complex")))

    def run(planner, q, seed, **options):
        r = simpnet.plan(*qs.queries[q], checker, planner, seed=seed, **options)
        ok = bool(r.success and checker.check_path(r.path, cfg.validate_resolution))
        return ok, r.planning_time, r.cost if ok else float("nan")

    for n in rounds:  # paper mode: the library's defaults but anytime and fallback
        rs = [run("simpnet", q, q, replan_attempts=n, **base) for q in range(len(qs))]
        ok = np.array([r[0] for r in rs])
        out[f"{env_name} paper-mode rounds={n}"] = {
            "solved_all": float(ok[qs.in_all].mean()), "solved_hard": float(ok[qs.hard].mean()),
            "median_ms": 1e3 * float(np.median([r[1] for r in rs])), "mean_ms": 1e3 * float(np.mean([r[1] for r in rs]))}
        print(env_name, n, out[f"{env_name} paper-mode rounds={n}"], flush=True)
    hybrid = dict(base, anytime=True, fallback=True, fallback_after=0.05, verify_resolution=cfg.validate_resolution)
    runs = {n: [] for n in (*rounds, "rrt-connect")}
    for rep in range(args.repeats):
        for q in np.flatnonzero(qs.hard):
            seed = int(q) + 1000 * rep
            for n in rounds:
                runs[n].append(run("simpnet", q, seed, replan_attempts=n, **hybrid))
            runs["rrt-connect"].append(run("rrt-connect", q, seed, time_limit=1.0, resolution=cfg.plan_resolution))
    rrt_t = np.median([r[1] for r in runs["rrt-connect"]])
    rrt_c = np.array([r[2] for r in runs["rrt-connect"]])
    for n, rs in runs.items():
        row = {"solved": float(np.mean([r[0] for r in rs])), "median_ms": 1e3 * float(np.median([r[1] for r in rs])),
               "plans": len(rs)}
        if n != "rrt-connect":
            ratio = np.array([r[2] for r in rs]) / rrt_c
            row.update(time_ratio=float(np.median([r[1] for r in rs]) / rrt_t),
                       median_cost_ratio=float(np.median(ratio[np.isfinite(ratio)])))
        out[f"{env_name} anytime-hybrid hard {'rounds=' + str(n) if n != 'rrt-connect' else 'rrt-connect (1 s)'}"] = row
        print(env_name, n, row, flush=True)
with open(args.out, "w") as f:
    json.dump(out, f, indent=1)
