"""Where SIMPNet's proposals collide: pure SIMPNet in paper mode (the evaluation's options,
seeds = query index) on the hard queries of paper-suite environments, every network call
recorded through the TorchScript backend. Per environment: success, proposals, the share of
proposals made from a collision-free state that land in collision, the share made from a
colliding state that get out again, and for the colliding ones which obstacle they hit (each
box the network sees, alone; self-collision or bounds; the furniture the network does not see)."""
import argparse, json
import numpy as np
import simpnet
from simpnet import workspaces
from simpnet.eval import EvalConfig, load_suite
from simpnet.eval.variants import BUDGET_PLANNER, VARIANTS
from simpnet.neural import TorchSampler

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--env", action="append", default=[],
                    help="paper-suite environment (repeatable; default complex-unseen-6obs, complex-unseen)")
parser.add_argument("--model", default=None, help="sampler file (default: the shipped complex SIMPNet)")
parser.add_argument("--queries", type=int, default=0, help="at most this many hard queries per environment (0: all)")
parser.add_argument("--out", default="bench_proposal_collisions.json")
args = parser.parse_args()


class Recording(TorchSampler):
    """The sampler, keeping (state, proposal) of every row of every call."""

    def __call__(self, node_features, q, q_target, obstacles, obstacle_mask, seed=None, **kw):  # noqa: ANN001
        out = super().__call__(node_features, q, q_target, obstacles, obstacle_mask, seed, **kw)
        self.calls.extend(zip(np.asarray(q, float), np.asarray(out, float)))
        return out


cfg = EvalConfig()
robot = simpnet.Robot.ur5e()
sampler = Recording(args.model or simpnet.planners.find_model("simpnet", "complex"))
out = {"model": str(sampler.path), "backend": "torchscript", "variant": BUDGET_PLANNER}
for env_name in args.env or ["complex-unseen-6obs", "complex-unseen"]:
    qs = load_suite("paper").environment(env_name).query_set
    checker = simpnet.CollisionChecker(robot, qs.scene)
    boxes = workspaces.network_boxes(qs.scene)
    alone = []
    for box in boxes:
        scene = simpnet.Scene()
        scene.add_box(box[:3], box[3:])
        alone.append(simpnet.CollisionChecker(robot, scene))
    bare = simpnet.CollisionChecker(robot, simpnet.Scene())
    options = dict(VARIANTS[BUDGET_PLANNER].options, resolution=cfg.plan_resolution,
                   replan_resolutions=cfg.replan_resolutions(), obstacles=boxes)
    hard = np.flatnonzero(qs.hard)[:args.queries or None]
    solved, sampler.calls = 0, []
    for q in hard:
        r = simpnet.plan(*qs.queries[q], checker, "simpnet", model=sampler, backend="torchscript",
                         time_limit=cfg.neural_time_limit, seed=int(q), **options)
        solved += bool(r.success)
    from_valid = np.array([checker.is_valid(a) for a, _ in sampler.calls], bool)
    lands = np.array([checker.is_valid(b) for _, b in sampler.calls], bool)
    hits = np.array([[not c.is_valid(b) for c in alone] + [not bare.is_valid(b)]
                     for (_, b), ok in zip(sampler.calls, from_valid & ~lands) if ok], bool).reshape(-1, len(boxes) + 1)
    share = lambda x: float(np.mean(x)) if len(x) else float("nan")  # noqa: E731
    out[env_name] = {
        "hard_queries": len(hard), "solved": solved / max(len(hard), 1), "proposals": len(sampler.calls),
        "from_valid": int(from_valid.sum()),
        "from_valid_colliding": share(~lands[from_valid]),
        "from_colliding_back_out": share(lands[~from_valid]),
        "colliding_hits": {"boxes": boxes.tolist(), "per_box": [share(h) for h in hits[:, :-1].T] if len(hits) else [],
                           "self_or_bounds": share(hits[:, -1]),
                           "furniture_only": share(~hits.any(axis=1))},
    }
    print(env_name, json.dumps(out[env_name]), flush=True)
with open(args.out, "w") as f:
    json.dump(out, f, indent=1)
