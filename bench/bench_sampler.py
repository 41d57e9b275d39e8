"""Cost of one sampler call through the Python backend (TorchSampler), per shipped model.

    python bench/bench_sampler.py [--models models/simpnet.pt ...] [--out bench/results/sampler.json]

Times TorchSampler.__call__ (numpy in, torch forward under no_grad, numpy out) at batch 1, the
planner's usual call, for each model file; one thread (torch.set_num_threads(1)). Writes JSON.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import time
from pathlib import Path

import numpy as np
import torch

import simpnet
from simpnet import neural, workspaces
from simpnet.learn import node_features_batch


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", nargs="*", type=Path, default=sorted(Path("models").glob("*.pt")))
    ap.add_argument("--calls", type=int, default=500)
    ap.add_argument("--out", type=Path, default=Path("bench/results/sampler.json"))
    args = ap.parse_args()
    torch.set_num_threads(1)
    robot = simpnet.Robot.ur5e()
    scene = workspaces.generate("complex", 1000)
    boxes = workspaces.network_boxes(scene).astype(np.float32)
    q = np.array([[0.3, -1.1, 0.9, -0.2, 1.4, -2.0]])
    g = np.array([[-0.8, -1.6, 1.2, -1.57, -1.57, 0.0]])
    rows = []
    for path in args.models:
        sampler = neural.TorchSampler(path)
        meta = sampler.metadata
        n_obs = meta.max_obstacles or len(boxes)
        obs = np.zeros((1, n_obs, 6), np.float32)
        obs[0, :len(boxes)] = boxes[:n_obs]
        mask = np.zeros((1, n_obs), bool)
        mask[0, :min(len(boxes), n_obs)] = True
        feats = node_features_batch(robot, q, g, meta.feature_kind).astype(np.float32)
        call = lambda: sampler(feats, q.astype(np.float32), g.astype(np.float32), obs, mask, seed=1)
        for _ in range(20):
            call()
        times = []
        for _ in range(args.calls):
            t = time.perf_counter()
            call()
            times.append(time.perf_counter() - t)
        rows.append({"model": str(path), "planner": meta.planner, "calls": args.calls,
                     "median_us": 1e6 * float(np.median(times)), "mean_us": 1e6 * float(np.mean(times)),
                     "p90_us": 1e6 * float(np.percentile(times, 90))})
        print(json.dumps(rows[-1]), flush=True)
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    except OSError:
        commit = None
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"backend": "python (TorchSampler)", "threads": 1, "commit": commit,
                                    "torch": torch.__version__, "results": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
