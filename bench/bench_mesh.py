"""Mesh links against their primitives: the shipped UR5e with every collision cylinder replaced by
a 32-sided prism STL that contains it (package:// paths), checked by both backends on random
states in the complex workspaces and random oriented scenes. Counts states the spheres call valid
that collide under FCL on the meshes (must be 0), the states where the mesh and primitive robots
differ, sphere counts, load and per-state check times. Writes JSON.

    python bench/bench_mesh.py --states 20000 --out bench_mesh.json
"""
import argparse
import json
import re
import struct
import tempfile
import time
from pathlib import Path

import numpy as np

import simpnet
from simpnet import workspaces

SIDES = 32


def prism_stl(path: Path, radius: float, length: float) -> None:
    """A SIDES-gon prism along z, centred, circumscribing the cylinder (radius, length)."""
    r = radius / np.cos(np.pi / SIDES)
    a = 2 * np.pi * np.arange(SIDES) / SIDES
    ring = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    lo, hi = -length / 2, length / 2
    tris = []
    for i in range(SIDES):
        p, q = ring[i], ring[(i + 1) % SIDES]
        tris += [((p[0], p[1], lo), (q[0], q[1], lo), (q[0], q[1], hi)),
                 ((p[0], p[1], lo), (q[0], q[1], hi), (p[0], p[1], hi)),
                 ((0, 0, lo), (q[0], q[1], lo), (p[0], p[1], lo)),
                 ((0, 0, hi), (p[0], p[1], hi), (q[0], q[1], hi))]
    with open(path, "wb") as f:
        f.write(b"prism".ljust(80, b" ") + struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<12fH", 0, 0, 0, *np.ravel(t), 0))


def meshed_ur5e(folder: Path) -> Path:
    """The UR5e URDF with each <cylinder> a package://meshed/<i>.stl prism."""
    text = Path(simpnet.Robot.ur5e().urdf_path).read_text()
    (folder / "meshed").mkdir()
    count = 0

    def to_mesh(m: re.Match) -> str:
        nonlocal count
        count += 1
        prism_stl(folder / "meshed" / f"{count}.stl", float(m.group(1)), float(m.group(2)))
        return f'<mesh filename="package://meshed/{count}.stl"/>'

    text = re.sub(r'<cylinder radius="([^"]+)" length="([^"]+)"/>', to_mesh, text)
    out = folder / "ur5e_meshed.urdf"
    out.write_text(text)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=20000, help="total states, split over the scenes")
    parser.add_argument("--scenes", type=int, default=5, help="scenes per kind")
    parser.add_argument("--out", default="bench_mesh.json")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        urdf = meshed_ur5e(Path(tmp))
        t0 = time.perf_counter()
        meshed = simpnet.Robot.from_urdf(urdf, package_dirs={"meshed": Path(tmp) / "meshed"})
        load_s = time.perf_counter() - t0
        primitive = simpnet.Robot.ur5e()
        report = {
            "robot": "ur5e, cylinders as 32-sided circumscribed prism STLs",
            "load_s": load_s, "self_collision_source": meshed.self_collision_source,
            "spheres_per_link": {"mesh": [len(s["radii"]) for s in meshed.collision_spheres],
                                 "primitive": [len(s["radii"]) for s in primitive.collision_spheres]},
            "mesh_overshoot_per_link": [s["mesh_overshoot"] for s in meshed.collision_spheres],
            "kinds": {},
        }
        kinds = {"complex": lambda s: workspaces.generate("complex", s),
                 "random_oriented": workspaces.random_oriented_scene}
        per_scene = max(1, args.states // (len(kinds) * args.scenes))
        false_valid_total = 0
        for kind, make in kinds.items():
            row = {"states": 0, "mesh_fcl_valid": 0, "spheres_false_valid": 0,
                   "mesh_vs_primitive_differ": 0, "us_per_state": {}}
            times = {}
            for seed in range(1, args.scenes + 1):
                scene = make(seed)
                qs = np.random.default_rng(seed).uniform(meshed.lower, meshed.upper, (per_scene, meshed.dof))
                verdicts = {}
                for name, robot in (("mesh", meshed), ("primitive", primitive)):
                    for backend in ("fcl", "spheres"):
                        checker = simpnet.CollisionChecker(robot, scene, backend=backend)
                        t = time.perf_counter()
                        verdicts[name, backend] = checker.is_valid_batch(qs)
                        key = f"{name}_{backend}"
                        times[key] = times.get(key, 0.0) + time.perf_counter() - t
                exact = verdicts["mesh", "fcl"]
                row["states"] += per_scene
                row["mesh_fcl_valid"] += int(exact.sum())
                row["spheres_false_valid"] += int((verdicts["mesh", "spheres"] & ~exact).sum())
                row["mesh_vs_primitive_differ"] += int((exact != verdicts["primitive", "fcl"]).sum())
            row["us_per_state"] = {k: 1e6 * v / row["states"] for k, v in times.items()}
            false_valid_total += row["spheres_false_valid"]
            report["kinds"][kind] = row
            print(kind, json.dumps(row))
    report["spheres_false_valid_total"] = false_valid_total
    Path(args.out).write_text(json.dumps(report, indent=2))
    print(json.dumps({k: report[k] for k in ("load_s", "spheres_per_link", "mesh_overshoot_per_link")}))
    if false_valid_total:
        raise SystemExit(f"FAIL: {false_valid_total} states valid under the spheres, colliding under FCL")


if __name__ == "__main__":
    main()
