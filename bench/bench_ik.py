"""IK on reachable poses: FK of random valid UR5e states in the paper's complex workspace, solved
by simpnet.ik (full pose, collision-free for the checker). Reports the share solved within
1 mm / 0.01 rad, and the median / p90 / max time per call. Also times Robot.from_urdf with the
self-collision pairs computed (an empty cache folder) and read from the disk cache. Writes JSON.

    python bench/bench_ik.py --poses 1000 --out bench_ik.json
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np

import simpnet
from simpnet import workspaces

_LOAD = "import sys, time, simpnet; t = time.perf_counter(); r = simpnet.Robot.ur5e(); " \
        "print(time.perf_counter() - t, r.self_collision_source)"


def load_times(repeats=3):
    """Robot.ur5e() load time in fresh processes: first with an empty cache, then cached."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, SIMPNET_CACHE_DIR=cache)
        runs = [subprocess.run([sys.executable, "-c", _LOAD], env=env, capture_output=True, text=True,
                               check=True).stdout.split() for _ in range(repeats + 1)]
    assert runs[0][1] == "computed" and all(r[1] == "cache" for r in runs[1:])
    return {"computed_s": float(runs[0][0]), "cached_s_median": float(np.median([float(r[0]) for r in runs[1:]]))}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="bench_ik.json")
    args = parser.parse_args()

    robot = simpnet.Robot.ur5e()
    scene = workspaces.generate("complex", 1000)
    checker = simpnet.CollisionChecker(robot, scene)
    rng = np.random.default_rng(args.seed)
    states = np.empty((0, robot.dof))
    while len(states) < args.poses:
        batch = rng.uniform(robot.lower, robot.upper, size=(4 * args.poses, robot.dof))
        states = np.vstack([states, batch[checker.is_valid_batch(batch)]])
    states = states[: args.poses]
    times, solved = [], 0
    for i, q in enumerate(states):
        position, quat = robot.ee_pose(q)
        t = time.perf_counter()
        sol = simpnet.ik(robot, position, quat, checker=checker, seed=i)
        times.append(time.perf_counter() - t)
        if sol is not None:
            p, r = robot.ee_pose(sol)
            angle = 2 * np.arccos(min(1.0, abs(float(np.dot(r, quat)))))
            solved += bool(np.linalg.norm(p - position) <= 1e-3 and angle <= 0.01 and checker.is_valid(sol))
    times = np.array(times)
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                cwd=os.path.dirname(os.path.abspath(__file__))).stdout.strip() or None
    except OSError:
        commit = None
    report = {"format": "simpnet.bench_ik", "commit": commit, "machine": platform.machine(),
              "poses": int(len(states)), "solved": solved, "solved_share": solved / len(states),
              "time_median_s": float(np.median(times)), "time_p90_s": float(np.percentile(times, 90)),
              "time_max_s": float(times.max()), "robot_load": load_times()}
    with open(args.out, "w") as f:
        json.dump(report, f, indent=1)
    print(json.dumps(report))


if __name__ == "__main__":
    main()
