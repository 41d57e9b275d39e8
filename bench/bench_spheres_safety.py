"""Safety sweep of the spheres backend against FCL: random states in the paper's complex and
simple workspaces (simpnet.workspaces.generate) and in random scenes of oriented boxes and
cylinders. Counts states the spheres call valid that collide under FCL (must be 0) and the share
of FCL-valid states the spheres reject. Writes JSON.

    python bench/bench_spheres_safety.py --states 1000000 --out spheres_safety.json
"""
import argparse
import json
import time

import numpy as np

import simpnet
from simpnet import workspaces


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=30000, help="total states, split over the scene kinds")
    parser.add_argument("--scenes", type=int, default=10, help="scenes per kind")
    parser.add_argument("--out", default="spheres_safety.json")
    args = parser.parse_args()
    robot = simpnet.Robot.ur5e()
    kinds = {
        "complex": lambda s: workspaces.generate("complex", s),
        "simple": lambda s: workspaces.generate("simple", s),
        "random_oriented": workspaces.random_oriented_scene,
    }
    per_scene = max(1, args.states // (len(kinds) * args.scenes))
    report = {"robot": "ur5e", "states_per_scene": per_scene, "kinds": {}}
    total_false_valid = 0
    for kind, make in kinds.items():
        states = fcl_valid = rejected = false_valid = 0
        t_fcl = t_spheres = 0.0
        for seed in range(1, args.scenes + 1):
            scene = make(seed)
            fcl = simpnet.CollisionChecker(robot, scene, backend="fcl")
            spheres = simpnet.CollisionChecker(robot, scene, backend="spheres")
            qs = np.random.default_rng(1000 + seed).uniform(robot.lower, robot.upper, size=(per_scene, robot.dof))
            t0 = time.perf_counter()
            exact = fcl.is_valid_batch(qs)
            t1 = time.perf_counter()
            fast = spheres.is_valid_batch(qs)
            t2 = time.perf_counter()
            t_fcl += t1 - t0
            t_spheres += t2 - t1
            states += per_scene
            fcl_valid += int(exact.sum())
            rejected += int((exact & ~fast).sum())
            false_valid += int((fast & ~exact).sum())
        total_false_valid += false_valid
        report["kinds"][kind] = {
            "scenes": args.scenes, "states": states, "fcl_valid": fcl_valid,
            "spheres_false_valid": false_valid,
            "fcl_valid_rejected_by_spheres": rejected / max(fcl_valid, 1),
            "us_per_state_fcl_batch": 1e6 * t_fcl / states, "us_per_state_spheres_batch": 1e6 * t_spheres / states,
        }
        print(kind, json.dumps(report["kinds"][kind]))
    report["total_states"] = sum(k["states"] for k in report["kinds"].values())
    report["total_false_valid"] = total_false_valid
    with open(args.out, "w") as f:
        json.dump(report, f, indent=2)
    return 1 if total_false_valid else 0


if __name__ == "__main__":
    raise SystemExit(main())
