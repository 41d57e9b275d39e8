"""``simpnet demo``: plan a hard query in an unseen complex workspace, SIMPNet vs RRTConnect."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import simpnet
from simpnet import workspaces


def _row(name: str, result) -> str:
    ok = "yes" if result.success else f"no ({result.status})"
    cost = f"{result.cost:6.2f}" if result.success else "     -"
    return (f"  {name:<14} {ok:<20} {result.planning_time * 1e3:9.1f} ms  cost {cost}  "
            f"collision checks {int(result.stats.get('collision_checks', 0)):>7}")


def run_demo(seed: int = 1000, out: Path = Path("demo_output"), time_limit: float = 5.0,
             pictures: bool = True) -> int:
    robot = simpnet.Robot.ur5e()
    scene = workspaces.generate("complex", seed)
    checker = simpnet.CollisionChecker(robot, scene)
    print(f"UR5e ({robot.dof} joints) in unseen complex workspace seed {seed}: "
          f"{len(scene)} obstacles, {len(workspaces.network_boxes(scene))} seen by the network")

    queries = workspaces.sample_queries(robot, scene, 20, seed=seed, checker=checker)
    hard = workspaces.hard_mask(checker, queries)
    start, goal = queries[int(np.argmax(hard))] if hard.any() else queries[0]
    print(f"query: {np.round(start, 2).tolist()} -> {np.round(goal, 2).tolist()} "
          f"(direct segment {'collides' if not checker.check_motion(start, goal) else 'is free'})")

    results = {}
    for planner in ("simpnet", "rrt-connect"):
        try:
            results[planner] = simpnet.plan(start, goal, checker, planner=planner,
                                            time_limit=time_limit, seed=0)
        except (FileNotFoundError, NotImplementedError) as err:
            print(f"  {planner:<14} skipped: {err}")
    for name, result in results.items():
        print(_row(name, result))
        if result.success:
            assert checker.check_path(result.path, 0.01), f"{name} returned an invalid path"

    out.mkdir(parents=True, exist_ok=True)
    record = {"seed": seed, "start": start.tolist(), "goal": goal.tolist(),
              "plans": {k: {"status": r.status, "planning_time": r.planning_time, "cost": r.cost,
                            "stats": r.stats, "path": r.path.tolist()} for k, r in results.items()}}
    (out / "demo.json").write_text(json.dumps(record, indent=1))
    if pictures:
        try:
            from simpnet import viz
        except ImportError:
            viz = None
        if viz is not None:
            for name, result in results.items():
                if result.success:
                    picture = out / f"{name}.png"
                    viz.plot_plan(scene, result.path, picture, robot=robot, title=name)
                    print(f"  picture: {picture}")
    print(f"results: {out / 'demo.json'}")
    return 0 if any(r.success for r in results.values()) else 1
