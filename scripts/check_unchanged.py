"""Behaviour-unchanged check (run with OMP_NUM_THREADS=1, from the repository root): re-plan the
first N queries of paper-suite environments exactly as the stored evaluation in results/paper
did (same seeds, options, TorchScript backend) and compare each run's status, cost and
collision-check count with the OMPL log it wrote. The cost is compared under the definition the
stored runs used (their records' cost_definition; runs from before it existed wrapped joint
differences into [-pi, pi)); the check count only when re-planning on the backend the stored
runs used (results/paper/config.json), since the backends test a motion's states in different
orders (same verdicts, another number of states before a collision).
Usage: check_unchanged.py [N=10] [BACKEND=spheres|fcl] (the collision backend to re-plan with)."""
import sys
from pathlib import Path

import numpy as np

import simpnet
from simpnet import workspaces
from simpnet.eval import load_suite
from simpnet.eval.jobs import plan_seed
from simpnet.neural import replan_resolutions_for

N = int(sys.argv[1]) if len(sys.argv) > 1 else 10
BACKEND = sys.argv[2] if len(sys.argv) > 2 else "spheres"


def wrapped_cost(path):
    """The cost the stored results were scored with (before SPEC 5.6 said unwrapped)."""
    d = np.diff(np.asarray(path, dtype=np.float64), axis=0)
    return float(np.linalg.norm(np.mod(d + np.pi, 2 * np.pi) - np.pi, axis=1).sum())



def parse(log):
    lines = Path(log).read_text().splitlines()
    out, i = {}, 0
    while i < len(lines):
        if lines[i].endswith("common properties") and i > 0:
            name = lines[i - 1]
            j = i + int(lines[i].split()[0]) + 1
            nprops = int(lines[j].split()[0])
            props = lines[j + 1:j + 1 + nprops]
            k = j + 1 + nprops
            nruns = int(lines[k].split()[0])
            rows = [r.split(";")[:-1] for r in lines[k + 1:k + 1 + nruns]]
            out[name] = [dict(zip([p.rsplit(" ", 1)[0] for p in props], [x.strip() for x in r])) for r in rows]
            i = k + nruns
        i += 1
    return out


import json

stored = json.loads(Path("results/paper/config.json").read_text())
STORED_CHECKER = stored["config"].get("checker", "fcl")
with open("results/paper/runs.jsonl") as f:
    WRAPPED = json.loads(f.readline()).get("cost_definition") is None
suite = load_suite("paper")
same = diff = 0
for env_name, variant, planner in [("complex-seen", "simpnet", "simpnet"), ("simple-unseen", "simpnet", "simpnet"),
                                   ("complex-seen", "rrt-connect-1s", "rrt-connect"),
                                   ("complex-unseen", "rrt-connect-1s", "rrt-connect")]:
    env = suite.environment(env_name)
    log = parse(f"results/paper/ompl/{env_name}.log")[variant]
    checker = simpnet.CollisionChecker(simpnet.Robot.ur5e(), env.query_set.scene, backend=BACKEND)
    for q in range(N):
        start, goal = env.query_set.queries[q]
        seed = plan_seed(0, "paper", env_name, q, variant)
        if planner == "simpnet":
            model = simpnet.planners.find_model("simpnet", env.model_family)
            r = simpnet.plan(start, goal, checker, "simpnet", model=str(model), time_limit=5.0, seed=seed,
                             resolution=0.01, replan_resolutions=replan_resolutions_for(0.01),
                             obstacles=workspaces.network_boxes(env.query_set.scene), backend="torchscript",
                             proposals=1)
        else:
            r = simpnet.plan(start, goal, checker, "rrt-connect", time_limit=1.0, seed=seed, resolution=0.01)
        old = log[q]
        same_checks = BACKEND != STORED_CHECKER or str(int(r.stats["collision_checks"])) == old["collision checks"]
        cost = wrapped_cost(r.path) if (r.success and WRAPPED) else r.cost
        ok = ((old["status"] == "6") == r.success and same_checks
              and (not r.success or abs(cost - float(old["solution length"])) < 1e-9))
        same += ok
        diff += not ok
        if not ok:
            print("DIFF", env_name, variant, q, r.status, r.cost, r.stats["collision_checks"], old)
print(f"{same} runs identical to the stored evaluation (status, cost, collision checks), {diff} different")
