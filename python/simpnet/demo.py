"""``simpnet demo``: hard queries in an unseen complex workspace, the shipped SIMPNet (pure
neural and with its classical fallback) against RRTConnect, on the same collision checker."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

import numpy as np

import simpnet
from simpnet import planners, workspaces
from simpnet.neural import replan_resolutions_for

#: Collision-check resolution (rad) every planner plans at and every path is re-checked at
#: (the evaluation's: SPEC's 0.05 lets paths graze obstacle corners between the checks).
RESOLUTION = 0.01
_NEURAL = {"resolution": RESOLUTION, "replan_resolutions": replan_resolutions_for(RESOLUTION)}
#: name -> (planner, options): what the demo compares.
PLANNERS = {
    "simpnet": ("simpnet", _NEURAL),
    "simpnet-hybrid": ("simpnet", {**_NEURAL, "fallback": True}),
    "rrt-connect": ("rrt-connect", {"resolution": RESOLUTION}),
}
#: Queries sampled to find the hard ones (their direct segment collides).
CANDIDATES = 100


def _cell(result) -> str:
    if not result.success:
        return f"{result.status:<8} {result.planning_time * 1e3:7.1f} ms {'':>10}"
    return f"{'solved':<8} {result.planning_time * 1e3:7.1f} ms  cost {result.cost:5.2f}"


def _plan_record(result) -> dict:
    return {"status": result.status, "planning_time": result.planning_time, "cost": result.cost,
            "stats": result.stats, "path": result.path.tolist()}


def run_demo(seed: int = 1000, out: Path = Path("demo_output"), time_limit: float = 5.0,
             pictures: bool = True, queries: int = 10, echo: Callable[[str], None] = lambda line: None,
             checker: str = "spheres", robot: "simpnet.Robot | None" = None,
             model: str | Path | None = None) -> int:
    """Plans ``queries`` hard queries of the unseen complex workspace ``seed`` with each of
    :data:`PLANNERS` at :data:`RESOLUTION`, prints a row per query and a summary, re-checks
    every returned path at it, and writes ``out/demo.json`` (every plan) and pictures of one query (the first
    that SIMPNet solved). ``echo`` receives the report line by line (the CLI prints it; the
    library itself prints nothing). ``robot``: the arm (default the UR5e); ``model``: the
    SIMPNet sampler file (default the shipped one, which is the UR5e's: another robot needs its
    own, see README "Your robot"). Returns 0 when some plan succeeded, 1 otherwise."""
    if queries < 1:
        raise ValueError(f"queries: expected an integer >= 1, got {queries}")
    label = "UR5e" if robot is None else robot.name
    robot = simpnet.Robot.ur5e() if robot is None else robot
    scene = workspaces.generate("complex", seed)
    checker = simpnet.CollisionChecker(robot, scene, backend=checker)  # "fcl" | "spheres"
    seen = workspaces.network_boxes(scene)  # the paper's view: furniture is not shown to the network
    echo(f"{label} ({robot.dof} joints) in unseen complex workspace seed {seed}: "
          f"{len(scene)} obstacles, {len(seen)} seen by the network")

    candidates = workspaces.sample_queries(robot, scene, max(CANDIDATES, queries), seed=seed, checker=checker)
    hard = workspaces.hard_mask(checker, candidates)
    order = np.concatenate([np.flatnonzero(hard), np.flatnonzero(~hard)])[:queries]
    echo(f"{len(order)} queries ({int(hard[order].sum())} hard: the direct segment collides), "
          f"time limit {time_limit:g} s, planned and re-checked at {RESOLUTION:g} rad")
    echo("  query  " + "".join(f"{name:<33}" for name in PLANNERS))

    runs: list[dict] = []
    for k, i in enumerate(order):
        start, goal = candidates[i]
        results = {}
        for name, (planner, options) in PLANNERS.items():
            if planners.REGISTRY[planner].neural:
                options = {**options, "obstacles": seen, "model": None if model is None else str(model)}
            try:
                results[name] = simpnet.plan(start, goal, checker, planner=planner,
                                             time_limit=time_limit, seed=k, **options)
            except FileNotFoundError as err:
                echo(f"  {name} skipped: {err}")
                return 1
            r = results[name]
            if r.success and not checker.check_path(r.path, RESOLUTION):
                raise RuntimeError(f"{name} returned a path that fails check_path at {RESOLUTION} rad")
        echo(f"  {k + 1:>5}  " + "".join(f"{_cell(results[name]):<33}" for name in PLANNERS))
        runs.append({"start": start.tolist(), "goal": goal.tolist(), "hard": bool(hard[i]),
                     "results": results})

    summary = {}
    echo("  " + "-" * (7 + 33 * len(PLANNERS)))
    for name in PLANNERS:
        rs = [run["results"][name] for run in runs]
        solved = [r for r in rs if r.success]
        summary[name] = {"solved": len(solved), "queries": len(rs),
                         "mean_time": float(np.mean([r.planning_time for r in rs])),
                         "mean_cost": float(np.mean([r.cost for r in solved])) if solved else None}
    totals = [f"{s['solved']}/{s['queries']} solved, {s['mean_time'] * 1e3:.0f} ms mean" for s in summary.values()]
    costs = ["-" if s["mean_cost"] is None else f"cost {s['mean_cost']:.2f} mean" for s in summary.values()]
    echo("  total  " + "".join(f"{t:<33}" for t in totals))
    echo("         " + "".join(f"{c:<33}" for c in costs))

    shown = next((run for run in runs if run["results"]["simpnet"].success), runs[0])
    records = [{"start": run["start"], "goal": run["goal"], "hard": run["hard"],
                "plans": {name: _plan_record(r) for name, r in run["results"].items()}} for run in runs]
    top = records[runs.index(shown)]
    out.mkdir(parents=True, exist_ok=True)
    record = {"seed": seed, "time_limit": time_limit, "summary": summary,
              # The shown query at the top level (what `simpnet show demo_output/demo.json` draws).
              "start": top["start"], "goal": top["goal"], "plans": top["plans"], "queries": records}
    (out / "demo.json").write_text(json.dumps(record, indent=1))
    if pictures:
        from simpnet import viz  # noqa: PLC0415 - matplotlib only when drawing

        echo(f"query {runs.index(shown) + 1} drawn:")
        for name, result in shown["results"].items():
            if result.success:
                picture = out / f"{name}.png"
                viz.plot_plan(scene, result.path, picture, robot=robot, title=name)
                echo(f"  picture: {picture}")
    echo(f"results: {out / 'demo.json'}")
    return 0 if any(s["solved"] for s in summary.values()) else 1
