"""One-batch overfit check of the sampler architectures (a sanity check before a baseline goes
in a table): each network, built from its shipped config, trains on one fixed batch of
synthetic samples (random UR5e states and goals, the next waypoint a 0.3 rad capped step
towards the goal, random boxes) with Adam; a network that cannot drive this loss down cannot
learn the real data either. Each kind runs with its config's dropout and with dropout 0
(and MPNet also as shipped before, with dropout after its last hidden layer, with dropout 0.1
and at half width). Also, per
kind at initialisation (dropout off), and per shipped sampler in models/ (trained, as exported):
how much the output changes when the angles (and goals) of joints 0 and 1 are swapped, against
how much it changes between unrelated inputs; a network whose output ignores which joint holds
which angle cannot predict per-joint steps. Writes JSON.

    OMP_NUM_THREADS=1 python scripts/overfit_check.py --steps 400 --out overfit.json
"""
import argparse
import json
import math
import os
import time
import tomllib
from pathlib import Path

import numpy as np
import torch
from torch import nn

import simpnet
from simpnet.learn.config import ModelConfig
from simpnet.learn.features import node_features_batch
from simpnet.learn.models import build_model

ROOT = Path(__file__).resolve().parent.parent


def batch(robot, size, boxes_per_sample, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-math.pi, math.pi, (size, robot.dof))
    goal = rng.uniform(-math.pi, math.pi, (size, robot.dof))
    nxt = q + np.clip(goal - q, -0.3, 0.3)
    boxes = np.concatenate([rng.uniform(-1, 1, (size, boxes_per_sample, 3)),
                            rng.uniform(0.1, 0.4, (size, boxes_per_sample, 3))], axis=2)
    return q, goal, boxes, np.stack([np.sin(nxt), np.cos(nxt)], -1)


def tensor(a):
    return torch.tensor(np.asarray(a), dtype=torch.float32)


def inputs(robot, q, goal, boxes, feature_kind):
    """The sampler's inputs (node features, q, goal, boxes, mask) for states q towards goal."""
    features = (tensor(node_features_batch(robot, q, goal, feature_kind)) if feature_kind != "none"
                else torch.zeros(len(q), robot.dof, 0))
    return features, tensor(q), tensor(goal), tensor(boxes), torch.ones(boxes.shape[:2], dtype=torch.bool)


def model_config(name, **overrides):
    values = tomllib.loads((ROOT / "configs" / f"{name}.toml").read_text())["model"]
    return ModelConfig(**{**values, **overrides})


def run(robot, data, config, steps, lr):
    torch.manual_seed(0)
    q, goal, boxes, target = data
    model = build_model(config, robot.dof, boxes.shape[1])
    args = inputs(robot, q, goal, boxes, config.feature_kind)
    target = tensor(target)
    optimiser = torch.optim.Adam(model.parameters(), lr=lr)
    model.train()
    curve, start = [], time.perf_counter()
    for step in range(steps):
        loss = nn.functional.mse_loss(model.sincos(*args), target)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        if step % max(1, steps // 20) == 0 or step == steps - 1:
            curve.append((step, round(loss.item(), 5)))
    model.eval()
    with torch.no_grad():
        final = nn.functional.mse_loss(model.sincos(*args), target).item()
    return {"first_loss": curve[0][1], "last_train_loss": curve[-1][1], "eval_loss_no_dropout": round(final, 5),
            "seconds": round(time.perf_counter() - start, 1), "curve": curve}


def joint_swap_sensitivity(robot, data, config, trained=None):
    """Mean |f(swapped) - f(x)| / mean |f(y) - f(x)| over the batch: near 0, the network cannot
    tell joint 0's angle from joint 1's. f: the network built from `config` at initialisation,
    or the exported (TorchScript) sampler file `trained`."""
    torch.manual_seed(0)
    q, goal, boxes, _ = data
    if trained is None:
        forward = build_model(config, robot.dof, boxes.shape[1]).eval().sincos
    else:
        forward = torch.jit.load(str(trained)).eval()
    swap = [1, 0] + list(range(2, robot.dof))

    def out(qq, gg):
        with torch.no_grad():
            return forward(*inputs(robot, qq, gg, boxes, config.feature_kind))

    base = out(q, goal)
    swapped = out(q[:, swap], goal[:, swap])
    other = out(np.roll(q, 1, axis=0), np.roll(goal, 1, axis=0))
    return float((swapped - base).abs().mean() / (other - base).abs().mean())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--lr", type=float, default=3e-4)
    parser.add_argument("--only", default="", help="run only the cases whose label contains this")
    parser.add_argument("--out", default="overfit.json")
    args = parser.parse_args()
    torch.set_num_threads(1)
    robot = simpnet.Robot.ur5e()
    data = batch(robot, args.batch, 7, seed=0)
    spec = {"mpnet_width_multiplier": 1.0, "mpnet_last_dropout": False}  # SPEC section 4's PNet
    cases = [
        ("simpnet", "simpnet-complex", {}),
        ("simpnet, dropout 0", "simpnet-complex", {"dropout": 0.0}),
        ("mpnet (SPEC: full widths, no dropout on the last hidden layer)", "mpnet-complex", spec),
        ("mpnet, dropout after every hidden layer, half widths (shipped before)", "mpnet-complex",
         {"mpnet_width_multiplier": 0.5, "mpnet_last_dropout": True}),
        ("mpnet, dropout 0", "mpnet-complex", {**spec, "dropout": 0.0}),
        ("mpnet, dropout 0.1, none on the last hidden layer", "mpnet-complex", {**spec, "dropout": 0.1}),
        ("mpnet at half widths (SPEC otherwise)", "mpnet-complex", {**spec, "mpnet_width_multiplier": 0.5}),
        ("kg-planner", "kg-planner-complex", {}),
        ("kg-planner, dropout 0", "kg-planner-complex", {"dropout": 0.0}),
    ]
    results = {"steps": args.steps, "batch": args.batch, "lr": args.lr, "load_average": os.getloadavg(),
               "runs": {}}
    for label, config_name, overrides in cases:
        if args.only not in label:
            continue
        r = run(robot, data, model_config(config_name, **overrides), args.steps, args.lr)
        results["runs"][label] = r
        print(f"{label:55s} first {r['first_loss']:.4f} train {r['last_train_loss']:.4f} "
              f"eval {r['eval_loss_no_dropout']:.4f} ({r['seconds']} s)", flush=True)
    results["joint_swap_sensitivity"] = {}
    for kind, config_name in (("simpnet", "simpnet-complex"), ("simpnet-relaxedfk", "simpnet-relaxedfk-complex"),
                              ("mpnet", "mpnet-complex"), ("kg-planner", "kg-planner-complex")):
        value = joint_swap_sensitivity(robot, data, model_config(config_name))
        results["joint_swap_sensitivity"][kind] = value
        print(f"joint 0/1 swap sensitivity at initialisation, {kind:18s} {value:.2e}", flush=True)
    # The same of the shipped (trained) samplers, where models/ holds them.
    results["joint_swap_sensitivity_trained"] = {}
    for name in ("simpnet-complex", "simpnet-relaxedfk-complex", "mpnet-complex", "kg-planner-complex",
                 "kg-planner-simple"):
        path = ROOT / "models" / f"{name}.pt"
        if path.is_file():
            value = joint_swap_sensitivity(robot, data, model_config(name), trained=path)
            results["joint_swap_sensitivity_trained"][name] = value
            print(f"joint 0/1 swap sensitivity of models/{name}.pt {value:.2e}", flush=True)
    Path(args.out).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
