"""Issue 5's acceptance check: every shipped model on 100 queries in 3 unseen workspaces per
family, pure neural mode (no fallback), against the paper's SIMPNet success.

    python scripts/check_models.py [--out docs/model_check.json]

Writes JSON and prints a Markdown table. Success = solved and the path passes check_path at the
planning resolution (0.05 rad); the share also valid at 0.01 rad is reported beside it.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

import simpnet
from simpnet import neural, workspaces

PAPER_SIMPNET_UNSEEN = {"simple": (0.97, 0.67), "complex": (0.65, 6.3)}  # success, time (s)
WORKSPACES = (2000, 2001, 2002)
PER_WORKSPACE = (34, 33, 33)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", nargs="*", default=None, help="model names in models/ (default: all)")
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--out", type=Path, default=Path("docs/model_check.json"))
    args = ap.parse_args()
    torch.set_num_threads(1)
    robot = simpnet.Robot.ur5e()
    names = args.models or sorted(p.stem for p in Path("models").glob("*.pt"))
    problems = {}
    for family in ("simple", "complex"):
        problems[family] = []
        for seed, n in zip(WORKSPACES, PER_WORKSPACE):
            scene = workspaces.generate(family, seed)
            checker = simpnet.CollisionChecker(robot, scene)
            for start, goal in workspaces.sample_queries(robot, scene, n, seed=seed, checker=checker):
                problems[family].append((checker, start, goal, workspaces.is_hard(checker, start, goal)))
    rows = []
    for name in names:
        meta = neural.TorchSampler(f"models/{name}.pt").metadata
        fams = [f for f in ("simple", "complex") if f in name] or ["simple", "complex"]
        for family in fams:
            if meta.max_obstacles and meta.max_obstacles < len(workspaces.network_boxes(problems[family][0][0].scene)):
                continue  # a concat model sized for fewer boxes cannot read this family
            res = []
            for i, (checker, start, goal, hard) in enumerate(problems[family]):
                r = simpnet.plan(start, goal, checker, planner=meta.planner, model=f"models/{name}.pt",
                                 time_limit=args.time_limit, seed=i,
                                 obstacles=workspaces.network_boxes(checker.scene))
                res.append((r.success, r.success and checker.check_path(r.path, 0.01), r.planning_time, hard))
            succ = float(np.mean([x[0] for x in res]))
            hard = [x for x in res if x[3]]
            rows.append({"model": name, "planner": meta.planner, "family": family, "queries": len(res),
                         "success": succ, "success_fine_0.01": float(np.mean([x[1] for x in res])),
                         "hard_queries": len(hard),
                         "hard_success": float(np.mean([x[0] for x in hard])) if hard else None,
                         "mean_time": float(np.mean([x[2] for x in res])),
                         "median_time": float(np.median([x[2] for x in res]))})
            print(json.dumps(rows[-1]), flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"workspace_seeds": WORKSPACES, "time_limit": args.time_limit,
                                    "date": time.strftime("%Y-%m-%d"), "rows": rows}, indent=1) + "\n")
    print("\n| model | family | success | hard success (n) | valid at 0.01 | mean time | paper SIMPNet (unseen) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        ps, pt = PAPER_SIMPNET_UNSEEN[r["family"]]
        hs = f"{100 * r['hard_success']:.0f} % ({r['hard_queries']})" if r["hard_success"] is not None else "-"
        print(f"| {r['model']} | {r['family']} | {100 * r['success']:.0f} % | {hs} | "
              f"{100 * r['success_fine_0.01']:.0f} % | {1e3 * r['mean_time']:.0f} ms | {100 * ps:.0f} % / {pt} s |")


if __name__ == "__main__":
    main()
