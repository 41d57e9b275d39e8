"""Native vs TorchScript sampler backends: the sampler call from Python, planning throughput
with 1 and 2 threads, and the planner's proposals K.

    python bench/bench_native.py [--queries 20] [--backends native torchscript] [--out bench/results/native.json]

Plans seeded hard queries of unseen complex workspaces with planner="simpnet" (the shipped
model), per backend; threads share one CollisionChecker per workspace. Writes JSON, with the
load average before and after (the machine may be shared: throughput over threads is only as
good as the cores that were free).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

import simpnet
from simpnet import neural, workspaces


def call_times(sampler, args, calls: int) -> float:
    times = []
    for i in range(calls):
        t0 = time.perf_counter()
        sampler(*args, i)
        times.append(time.perf_counter() - t0)
    return float(np.median(times) * 1e6)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--queries", type=int, default=20)
    ap.add_argument("--calls", type=int, default=300)
    ap.add_argument("--backends", nargs="+", choices=("native", "torchscript"), default=["native", "torchscript"])
    ap.add_argument("--out", type=Path, default=Path("bench/results/native.json"))
    args = ap.parse_args()
    import torch

    torch.set_num_threads(1)
    robot = simpnet.Robot.ur5e()
    model = neural.default_model_path("simpnet")
    ts = neural.load_sampler(model, "simpnet")
    native = neural.load_native(model, "simpnet")
    out: dict = {"commit": subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], capture_output=True,
                                          text=True).stdout.strip(), "model": str(model), "call_us": {},
                "load_average_before": os.getloadavg()}
    scene = workspaces.generate("complex", 1000)
    boxes = workspaces.network_boxes(scene)
    for batch in (1, 16):
        q = np.zeros((batch, 6), np.float32)
        target = np.full((batch, 6), 0.5, np.float32)
        feats = simpnet._core.node_features_batch(robot, q, target, "full")
        obs = np.zeros((batch, 7, 6), np.float32)
        obs[:, :len(boxes)] = boxes
        mask = np.zeros((batch, 7), bool)
        mask[:, :len(boxes)] = True
        call = [feats, q, target, obs, mask]
        out["call_us"][f"batch{batch}"] = {"torchscript": call_times(ts, call, args.calls),
                                           "native_from_python": call_times(native, call, args.calls)}
    checker = simpnet.CollisionChecker(robot, scene)
    queries = workspaces.sample_queries(robot, scene, args.queries, seed=7, checker=checker)
    pairs = [(qr[0], qr[1]) for qr in queries]  # (n, 2, dof) start/goal pairs

    def run(backend: str, threads: int, proposals: int = 1) -> dict:
        def one(i: int):
            s, g = pairs[i % len(pairs)]
            return neural.plan_neural(checker, s, g, "simpnet", backend=backend, seed=i, time_limit=5.0,
                                      obstacles=boxes, proposals=proposals)
        t0 = time.perf_counter()
        with ThreadPoolExecutor(threads) as pool:
            results = list(pool.map(one, range(2 * len(pairs))))
        wall = time.perf_counter() - t0
        return {"plans_per_s": len(results) / wall, "success": float(np.mean([r.success for r in results])),
                "median_time_s": float(np.median([r.planning_time for r in results]))}

    out["planning"] = {b: {f"threads{t}": run(b, t) for t in (1, 2)} for b in args.backends}
    for b in out["planning"]:
        p = out["planning"][b]
        p["speedup_2_threads"] = p["threads2"]["plans_per_s"] / p["threads1"]["plans_per_s"]
    out["proposals"] = {f"k{k}": run("native", 1, k) for k in (1, 2, 4, 8, 16)}
    out["load_average_after"] = os.getloadavg()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=1))
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
