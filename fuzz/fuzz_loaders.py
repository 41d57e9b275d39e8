"""Coverage-guided fuzzing (atheris, libFuzzer underneath) of SIMPNet's file and data loaders.

    python fuzz/fuzz_loaders.py --corpus DIR          seed inputs, DIR/<target>/seed-*
    python fuzz/fuzz_loaders.py TARGET [libFuzzer flags] [CORPUS_DIR ...]

TARGET is one of TARGETS (scene, scene-file, query-set, suite, shard, manifest, urdf, model, native).
Each target feeds the bytes to one loader; the loader must either return or raise ValueError
(FileNotFoundError cannot happen: the file always exists). Any other exception is a finding
and atheris stops with its traceback; a crash or hang of the native code (urdfdom, KDL, FCL,
torch.jit.load) is reported by libFuzzer. See fuzz/README.md for the by-hand runs;
tests/python/test_fuzz.py runs every target for a bounded, seeded number of iterations.
"""

from __future__ import annotations

import atexit
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Callable

try:
    import atheris
except ImportError:  # the targets still run under tests/python/test_fuzz.py's own mutator
    atheris = None

if atheris is not None:
    # Coverage of the loaders only (instrumenting all of simpnet, matplotlib users included,
    # makes start-up take tens of seconds).
    with atheris.instrument_imports(include=["simpnet.scene", "simpnet.workspaces", "simpnet.neural",
                                             "simpnet.data.shards", "simpnet.eval.suites"]):
        import simpnet
        from simpnet import neural, workspaces
        from simpnet.data import load_manifest, read_shard
        from simpnet.eval import suites
else:
    import simpnet
    from simpnet import neural, workspaces
    from simpnet.data import load_manifest, read_shard
    from simpnet.eval import suites

#: The documented errors of a loader given bad bytes.
ACCEPTED = (ValueError,)

# Inputs go through real files (the loaders take paths): in memory where the system has it.
_SCRATCH = Path(tempfile.mkdtemp(prefix="simpnet-fuzz-",
                                 dir="/dev/shm" if os.access("/dev/shm", os.W_OK) else None))
atexit.register(shutil.rmtree, _SCRATCH, ignore_errors=True)


def _as_file(data: bytes, name: str) -> Path:
    path = _SCRATCH / name
    path.write_bytes(data)
    return path


def _json(data: bytes):
    """The bytes as JSON; None (and no test) when they are not JSON at all."""
    try:
        return json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError):
        return None


_ROBOT: list = []


def scene(data: bytes) -> None:
    value = _json(data)
    if value is not None:
        result = simpnet.Scene.from_dict(value)
        simpnet.Scene.from_dict(result.to_dict())  # what loads must round-trip
        if not _ROBOT:
            _ROBOT.append(simpnet.Robot.ur5e())
        # What loads must be checkable (FCL's broadphase once crashed on extreme sizes).
        checker = simpnet.CollisionChecker(_ROBOT[0], result)
        checker.is_valid([0.0, -1.2, 1.2, -1.57, -1.57, 0.0])


def scene_file(data: bytes) -> None:
    simpnet.Scene.load(_as_file(data, "scene.json"))


def query_set(data: bytes) -> None:
    workspaces.QuerySet.load(_as_file(data, "queries.json"))


def suite(data: bytes) -> None:
    suites.Suite.load(_as_file(data, "suite.json"))


def shard(data: bytes) -> None:
    read_shard(_as_file(data, "shard.npz"))


def manifest(data: bytes) -> None:
    folder = _SCRATCH / "dataset"
    folder.mkdir(exist_ok=True)
    (folder / "manifest.json").write_bytes(data)
    load_manifest(folder)


def urdf(data: bytes) -> None:
    robot = simpnet.Robot.from_urdf_string(data.decode("utf-8", errors="replace"),
                                           self_collision_samples=20)
    q = (robot.lower + robot.upper) / 2
    positions = robot.joint_positions(q)
    assert positions.shape == (robot.dof, 3)
    checker = simpnet.CollisionChecker(robot, simpnet.Scene())
    checker.is_valid(q)


def model(data: bytes) -> None:
    sampler = neural.TorchSampler(_as_file(data, "model.pt"))
    assert sampler.metadata.dof >= 1


def native(data: bytes) -> None:
    sampler = simpnet._core.NativeSampler(str(_as_file(data, "model.simpnet")))
    assert 1 <= sampler.dof <= simpnet._core.MAX_SAMPLER_DOF


TARGETS: dict[str, Callable[[bytes], None]] = {
    "scene": scene, "scene-file": scene_file, "query-set": query_set, "suite": suite,
    "shard": shard, "manifest": manifest, "urdf": urdf, "model": model, "native": native,
}


def _with_metadata(archive: bytes, **changes: object) -> bytes:
    """A sampler archive whose simpnet.json has ``changes`` applied (sizes a file may declare)."""
    import io  # noqa: PLC0415
    import zipfile  # noqa: PLC0415

    out = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(archive)) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename.endswith("extra/" + neural.METADATA_FILE):
                data = json.dumps({**json.loads(data), **changes}).encode()
            dst.writestr(info, data)
    return out.getvalue()


TWO_JOINTS = """<robot name="two">
 <link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
 <link name="l1"><collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision></link>
 <link name="l2"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
 <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/>
  <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
 <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2"/>
  <axis xyz="0 1 0"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/></joint>
</robot>
"""


_URDF_CORPUS = Path(__file__).with_name("corpus") / "urdf"


def write_corpus(root: str | os.PathLike, targets: list[str] | None = None) -> dict[str, Path]:
    """Seed inputs for each target: valid files, so mutations start from the real formats
    (``root/<target>/seed-*``), and for some targets inputs that must be refused
    (``refused-*``). Returns the folders."""
    import numpy as np  # noqa: PLC0415
    from simpnet.data import shards  # noqa: PLC0415

    root = Path(root)
    robot = simpnet.Robot.ur5e()
    scene_obj = simpnet.Scene()
    scene_obj.add_box([0.5, 0, 0.1], [0.2, 0.3, 0.2], [0, 0, 0.3, 0.95], name="crate")
    scene_obj.add_cylinder([0, 0.5, 0.3], 0.05, 0.4)
    scene_obj.add_sphere([0.3, -0.4, 0.5], 0.1)
    scene_obj.add_mesh([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], [[0, 1, 2], [0, 1, 3]], [0.2, 0.2, 0.2])
    scene_text = json.dumps(scene_obj.to_dict())
    qs = workspaces.make_query_set(robot, "simple", 0, n=2)
    env = suites.Environment("simple-seen", qs, "simple")
    seeds: dict[str, list[bytes]] = {
        "scene": [scene_text.encode(), json.dumps(simpnet.Scene().to_dict()).encode()],
        "scene-file": [scene_text.encode()],
        "query-set": [json.dumps(qs.to_dict()).encode()],
        "suite": [suites.Suite("fuzz", "seed", [env]).to_json().encode()],
        "manifest": [json.dumps({"format": "simpnet.dataset", "config": {}, "shards": []}).encode()],
        "urdf": [TWO_JOINTS.encode(), Path(simpnet.__file__).with_name("robots").joinpath("ur5e.urdf").read_bytes()]
        + [p.read_bytes() for p in sorted(_URDF_CORPUS.glob("tree-*.urdf"))],
    }
    path = _SCRATCH / "seed-shard.npz"
    shards.write_shard(path, paths=[np.zeros((2, 6)), np.ones((3, 6))], queries=np.zeros((2, 2, 6)),
                       attempted=3, boxes=np.zeros((1, 6)), scene_json=scene_text,
                       meta={"family": "simple", "workspace_seed": 0, "index": 0})
    seeds["shard"] = [path.read_bytes()]
    if targets is None or "model" in targets:
        import torch  # noqa: PLC0415

        class Step(torch.nn.Module):
            def forward(self, node_features, q, q_target, obstacles, obstacle_mask):
                return q + 0.5 * (q_target - q)

        model_path = _SCRATCH / "seed-model.pt"
        neural.save_sampler(Step(), model_path, neural.SamplerMetadata("simpnet", "full", 6, "ur5e"))
        seeds["model"] = [model_path.read_bytes()]
    small_native = Path(__file__).resolve().parent.parent / "models" / "kg-planner-simple.simpnet"
    if small_native.is_file():
        seeds["native"] = [small_native.read_bytes()]
    # Inputs that must be refused, mutated like the rest: the libFuzzer corpus's URDF graphs
    # (loops, two parents, two roots, dangling joints, duplicate names, floating and planar
    # joints, no joints: fuzz/corpus/urdf/structure-*).
    refused = {"urdf": [p.read_bytes() for p in sorted(_URDF_CORPUS.glob("structure-*.urdf"))]}
    # Sizes from a file that must be refused before anything is allocated: a 2 KB model asking
    # for a billion box slots or 2**40 joints; a truncated native file.
    if "model" in seeds:
        refused["model"] = [_with_metadata(seeds["model"][0], max_obstacles=10**9),
                            _with_metadata(seeds["model"][0], max_obstacles=2**31),
                            _with_metadata(seeds["model"][0], dof=2**40)]
    if "native" in seeds:
        refused["native"] = [seeds["native"][0][: len(seeds["native"][0]) // 2]]
    folders = {}
    for name, items in seeds.items():
        if targets is not None and name not in targets:
            continue
        folder = root / name
        folder.mkdir(parents=True, exist_ok=True)
        for i, item in enumerate(items):
            (folder / f"seed-{i}").write_bytes(item)
        for i, item in enumerate(refused.get(name, [])):
            (folder / f"refused-{i}").write_bytes(item)
        folders[name] = folder
    return folders


def one_input(target: Callable[[bytes], None]) -> Callable[[bytes], None]:
    def run(data: bytes) -> None:
        try:
            target(data)
        except ACCEPTED:
            pass
    return run


def main() -> None:
    if len(sys.argv) == 3 and sys.argv[1] == "--corpus":
        for name, folder in write_corpus(sys.argv[2]).items():
            print(f"{name}: {folder}")
        return
    if atheris is None:
        sys.exit("fuzz_loaders.py: pip install atheris")
    if len(sys.argv) < 2 or sys.argv[1] not in TARGETS:
        sys.exit(f"usage: {sys.argv[0]} TARGET [libFuzzer flags] [CORPUS ...]; TARGET in {sorted(TARGETS)}")
    target = TARGETS[sys.argv[1]]
    if sys.argv[1] == "model":
        import torch  # noqa: F401,PLC0415 - loaded before fuzzing so its start-up is not a "hang"
    os.environ.setdefault("SIMPNET_OMPL_LOG", "none")
    atheris.Setup([sys.argv[0]] + sys.argv[2:], one_input(target))
    atheris.Fuzz()


if __name__ == "__main__":
    main()
