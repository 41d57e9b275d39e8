"""Safety sweep of the sphere backends ("spheres", "cover") against FCL: random states in the
paper's complex and simple workspaces (simpnet.workspaces.generate) and in random scenes of
oriented boxes and cylinders. Counts, per backend, the states it calls valid that collide under
FCL (must be 0) and the share of FCL-valid states it rejects (the exact "spheres": about none;
"cover", the spheres alone: those within about the cover's overshoot of a contact). Writes JSON.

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
    backends = ("spheres", "cover")
    report = {"robot": "ur5e", "states_per_scene": per_scene, "backends": list(backends), "kinds": {}}
    total_false_valid = 0
    for kind, make in kinds.items():
        states = fcl_valid = 0
        t_fcl = 0.0
        rejected, false_valid, seconds = ({b: 0 for b in backends} for _ in range(3))
        for seed in range(1, args.scenes + 1):
            scene = make(seed)
            qs = np.random.default_rng(1000 + seed).uniform(robot.lower, robot.upper, size=(per_scene, robot.dof))
            fcl = simpnet.CollisionChecker(robot, scene, backend="fcl")
            t0 = time.perf_counter()
            exact = fcl.is_valid_batch(qs)
            t_fcl += time.perf_counter() - t0
            states += per_scene
            fcl_valid += int(exact.sum())
            for backend in backends:
                checker = simpnet.CollisionChecker(robot, scene, backend=backend)
                t0 = time.perf_counter()
                fast = checker.is_valid_batch(qs)
                seconds[backend] += time.perf_counter() - t0
                rejected[backend] += int((exact & ~fast).sum())
                false_valid[backend] += int((fast & ~exact).sum())
        total_false_valid += sum(false_valid.values())
        row = {"scenes": args.scenes, "states": states, "fcl_valid": fcl_valid,
               "us_per_state_fcl_batch": 1e6 * t_fcl / states}
        for backend in backends:
            row[f"{backend}_false_valid"] = false_valid[backend]
            row[f"fcl_valid_rejected_by_{backend}"] = rejected[backend] / max(fcl_valid, 1)
            row[f"us_per_state_{backend}_batch"] = 1e6 * seconds[backend] / states
        report["kinds"][kind] = row
        print(kind, json.dumps(row))
    report["total_states"] = sum(k["states"] for k in report["kinds"].values())
    report["total_false_valid"] = total_false_valid
    with open(args.out, "w") as f:
        json.dump(report, f, indent=2)
    return 1 if total_false_valid else 0


if __name__ == "__main__":
    raise SystemExit(main())
