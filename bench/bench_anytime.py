"""Pure SIMPNet in the paper's mode (fixed replanning rounds) vs anytime mode (restarts until the
time limit, SPEC 5.7), with the hybrid (paper mode + RRTConnect fallback) and RRTConnect beside them, on hard unseen complex queries: the paper
suite's complex-unseen layout and the extended suite's ten unseen complex workspaces. Same
checker, same plan resolution (0.01 rad) and the evaluator's re-check (0.002 rad), the shipped
default model, interleaved per query; anytime and the hybrid hold their paths to the re-check
themselves (verify_resolution, as `simpnet eval` runs them), paper mode and RRTConnect return what
they planned; every neural variant otherwise has simpnet.plan's defaults (4 proposals per network
call, the obstacle encoder without dropout, 3 halvings of corner cutting, a round of shortcutting) unless
its name says. Run with OMP_NUM_THREADS=1; writes JSON."""
import argparse
import json
import os
import platform
import time

import numpy as np

import simpnet
from simpnet import _core, workspaces
from simpnet._provenance import git_commit
from simpnet.eval import load_suite
from simpnet.eval.variants import ANYTIME_HYBRID_WAIT
from simpnet.neural import DEFAULT_CORNER_CUTS, replan_resolutions_for

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--queries", type=int, default=100, help="hard queries of the paper's complex-unseen")
parser.add_argument("--per-workspace", type=int, default=5,
                    help="hard queries of each of the extended suite's unseen complex workspaces")
parser.add_argument("--time-limit", type=float, default=5.0)
parser.add_argument("--no-rrt", action="store_true", help="skip RRTConnect and the hybrid")
parser.add_argument("--simplify", action="store_true",
                    help="also the hybrid and the anytime hybrid (fallback_after 0.05 s) with simplify=True "
                         "(OMPL's simplifier on every path the network built, in the time left)")
parser.add_argument("--fallback-after", type=float, action="append", default=[],
                    help="also the anytime hybrid whose fallback waits this many seconds (repeatable)")
parser.add_argument("--corner-cuts", type=int, action="append", default=[],
                    help="also the anytime hybrid (fallback_after 0.05 s) with this many corner-cutting "
                         "halvings (repeatable; 0: none, as before corner cutting; simpnet.plan's default: 3)")
parser.add_argument("--shortcut-rounds", type=int, action="append", default=[],
                    help="also the anytime hybrid (fallback_after 0.05 s) with this many rounds of shortcutting "
                         "(repeatable; 0: none, as before shortcutting; simpnet.plan's default: 1)")
parser.add_argument("--encoder-dropout", action="store_true",
                    help="also the anytime hybrid (fallback_after 0.05 s) with dropout in the obstacle encoder "
                         "(encoder_dropout=True, the paper's sampler; simpnet.plan's default: False)")
parser.add_argument("--cut-rrt", action="store_true",
                    help="also RRTConnect's returned path with the same corner cutting (_core.cut_corners, the "
                         "default halvings, checked at both resolutions; its time added): what the cut would "
                         "give the classical planner")
parser.add_argument("--repeats", type=int, default=1,
                    help="plan every query this many times (RRTConnect with a new seed each time), every "
                         "variant interleaved, and pool the runs: the medians' run-to-run noise shrinks")
parser.add_argument("--seen", action="store_true",
                    help="the seen complex workspaces instead (the paper's complex-seen layout, the "
                         "extended suite's seen ones): where --fallback-after is chosen")
parser.add_argument("--out", default="bench_anytime.json")
args = parser.parse_args()

RESOLUTION, RECHECK = 0.01, 0.002
model = simpnet.planners.find_model("simpnet", "complex")
if model is None:
    raise SystemExit("no shipped simpnet-complex model (models/simpnet-complex.pt)")
problems = []  # (workspace name, environment, query index)
layout = "complex-seen" if args.seen else "complex-unseen"
paper = load_suite("paper").environment(layout)
problems += [(f"paper/{layout}", paper, int(i)) for i in np.flatnonzero(paper.query_set.hard)[:args.queries]]
if args.per_workspace > 0:
    for env in load_suite("extended").environments:
        if env.family == "complex" and env.seen == args.seen:
            problems += [(f"extended/{env.name}", env, int(i))
                         for i in np.flatnonzero(env.query_set.hard)[:args.per_workspace]]

variants = {"paper": {}, "anytime": {"anytime": True, "verify_resolution": RECHECK}}
if not args.no_rrt:
    variants["hybrid"] = {"fallback": True, "verify_resolution": RECHECK}
    # The hybrid before simplify_fallback: a path RRTConnect helped build returned as joined.
    variants["hybrid-as-joined"] = {**variants["hybrid"], "simplify_fallback": False}
    # The anytime hybrid as the library runs it (fallback_after 0.05 s), which the variants below vary.
    anytime_hybrid = {**variants["hybrid"], "anytime": True, "fallback_after": ANYTIME_HYBRID_WAIT}
    if args.simplify:
        variants["hybrid-simplify"] = {**variants["hybrid"], "simplify": True}
        variants["hybrid-anytime-simplify"] = {**anytime_hybrid, "simplify": True}
    for after in args.fallback_after:
        variants[f"hybrid-anytime-{after:g}s"] = {**anytime_hybrid, "fallback_after": after}
    for cuts in args.corner_cuts:
        variants[f"hybrid-anytime-cuts{cuts}"] = {**anytime_hybrid, "corner_cuts": cuts}
    for rounds in args.shortcut_rounds:
        variants[f"hybrid-anytime-shortcut{rounds}"] = {**anytime_hybrid, "shortcut_rounds": rounds}
    if args.encoder_dropout:
        variants["hybrid-anytime-encoder-dropout"] = {**anytime_hybrid, "encoder_dropout": True}
    variants["rrt-connect"] = None
    if args.cut_rrt:
        variants["rrt-connect-cut"] = None  # RRTConnect's run above, its path then cut


class CutRun:
    """A classical run whose path went through the neural planners' corner cutting afterwards."""

    def __init__(self, r, path, seconds, kept):
        self.success, self.status, self.path = r.success, r.status, path
        self.planning_time = r.planning_time + seconds
        self.cost = simpnet.path_cost(path) if r.success else r.cost
        self.stats = {"corner_cut": float(kept), "cut_time": seconds}


def cut_rrt(checker, r):
    if not r.success or len(r.path) <= 2:
        return CutRun(r, r.path, 0.0, False)
    began = time.perf_counter()
    cut = _core.cut_corners(checker, r.path, RESOLUTION, DEFAULT_CORNER_CUTS, RECHECK)
    kept = len(cut) > len(r.path) and checker.check_path(cut, RESOLUTION) and checker.check_path(cut, RECHECK)
    return CutRun(r, cut if kept else r.path, time.perf_counter() - began, kept)


checkers: dict[str, simpnet.CollisionChecker] = {}
runs: dict[str, list[dict]] = {v: [] for v in variants}
load_before = os.getloadavg()
started = time.time()
for (name, env, q), rep in ((problem, rep) for problem in problems for rep in range(args.repeats)):
    scene = env.query_set.scene
    if name not in checkers:
        checkers[name] = simpnet.CollisionChecker(simpnet.Robot.ur5e(), scene)
    checker = checkers[name]
    start, goal = env.query_set.queries[q]
    for variant, extra in variants.items():
        if variant == "rrt-connect-cut":
            r = cut_rrt(checker, r)  # r: this query's RRTConnect run, planned just before
        elif extra is None:
            r = simpnet.plan(start, goal, checker, "rrt-connect", time_limit=args.time_limit, seed=q + 1000 * rep,
                             resolution=RESOLUTION)
        else:
            r = simpnet.plan(start, goal, checker, "simpnet", model=str(model), time_limit=args.time_limit,
                             seed=q, resolution=RESOLUTION, replan_resolutions=replan_resolutions_for(RESOLUTION),
                             obstacles=workspaces.network_boxes(scene), **extra)
        solved = bool(r.success and checker.check_path(r.path, RECHECK))
        runs[variant].append({"workspace": name, "query": q, "rep": rep, "status": r.status, "solved": solved,
                              "time": r.planning_time, "cost": r.cost if solved else None,
                              "restarts": r.stats.get("restarts"), "replans": r.stats.get("replans"),
                              "whole_query_fallback": r.stats.get("whole_query_fallback"),
                              "fallback_used": r.stats.get("fallback_used"),
                              "corner_cut": r.stats.get("corner_cut"), "cut_time": r.stats.get("cut_time"),
                              "shortcut": r.stats.get("shortcut"), "shortcut_time": r.stats.get("shortcut_time")})


def summary(rs):
    t = np.array([r["time"] for r in rs])
    costs = [r["cost"] for r in rs if r["solved"]]
    statuses: dict[str, int] = {}
    for r in rs:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    restarts = [r["restarts"] for r in rs if r["restarts"] is not None]
    cuts = [r["corner_cut"] for r in rs if r["corner_cut"] is not None]
    return {"queries": len(rs), "solved_pct": 100.0 * float(np.mean([r["solved"] for r in rs])),
            "median_time_s": float(np.median(t)), "mean_time_s": float(t.mean()),
            "median_cost": float(np.median(costs)) if costs else None, "statuses": statuses,
            "mean_restarts": float(np.mean(restarts)) if restarts else None,
            "corner_cut_pct": 100.0 * float(np.mean(cuts)) if cuts else None}


# Per-query cost ratio against RRTConnect where both solved (the "median per-query cost").
out = {"commit": git_commit(), "host": platform.node(), "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
       "model": str(model), "repeats": args.repeats, "time_limit_s": args.time_limit, "plan_resolution": RESOLUTION,
       "recheck_resolution": RECHECK, "loadavg_before": load_before, "loadavg_after": os.getloadavg(),
       "cpu_count": os.cpu_count(), "wall_s": time.time() - started,
       "subsets": {}}
for subset in ("all", f"paper/{layout}", "extended"):
    pick = [i for i, r in enumerate(runs["paper"]) if subset == "all" or r["workspace"].startswith(subset)]
    if not pick:
        continue
    block = {v: summary([runs[v][i] for i in pick]) for v in variants}
    if "rrt-connect" in variants:
        for v in [name for name in variants if name != "rrt-connect"]:
            ratios = [runs[v][i]["cost"] / runs["rrt-connect"][i]["cost"] for i in pick
                      if runs[v][i]["solved"] and runs["rrt-connect"][i]["solved"]]
            block[v]["median_cost_over_rrt"] = float(np.median(ratios)) if ratios else None
    out["subsets"][subset] = block
print(json.dumps(out, indent=1))
with open(args.out, "w") as f:
    json.dump({**out, "runs": runs}, f, indent=1)
