import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import simpnet
from simpnet.data import CollectConfig, OracleConfig, collect, iter_paths, load_manifest, read_shard

ORACLE = OracleConfig(planner="rrt-star", min_iterations=50, max_iterations=3000, time_limit=5.0)
SMALL = CollectConfig(families=("simple",), workspace_seeds=(0,), paths_per_workspace=6,
                      shard_size=2, seed=3, oracle=ORACLE)


def shard_bytes(root: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((root / "shards").glob("*.npz"))}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    root = tmp_path_factory.mktemp("reference")
    manifest = collect(SMALL, root, backend="serial", progress=False)
    return root, manifest


def test_small_collection(reference):
    root, manifest = reference
    assert manifest["complete"] and manifest["paths"] == 6 and len(manifest["shards"]) == 3
    assert load_manifest(root)["config_digest"] == SMALL.digest()
    robot = simpnet.Robot.ur5e()
    for item in iter_paths(root):
        scene = simpnet.workspaces.generate(item.family, item.workspace_seed)
        checker = simpnet.CollisionChecker(robot, scene)
        assert item.boxes.shape == (4, 6)
        for path in item.paths:
            assert path.shape[1] == 6 and len(path) >= 2
            assert checker.check_path(path, ORACLE.resolution)
    shard = read_shard(root / "shards" / manifest["shards"][0]["file"])
    assert shard.meta["family"] == "simple" and shard.attempted >= len(shard.paths)
    for (start, goal), path in zip(shard.queries, shard.paths):
        np.testing.assert_array_equal(path[0], start)
        np.testing.assert_array_equal(path[-1], goal)


def test_same_command_same_bytes(reference, tmp_path):
    root, _ = reference
    collect(SMALL, tmp_path, backend="process", workers=2, progress=False)
    assert shard_bytes(tmp_path) == shard_bytes(root)


def test_the_fcl_checker_collects_the_same_paths(reference, tmp_path):
    # Same verdicts, so the same seeded oracle paths; the backend is part of the settings.
    root, _ = reference
    import dataclasses
    fcl = dataclasses.replace(SMALL, oracle=dataclasses.replace(ORACLE, checker="fcl"))
    assert SMALL.oracle.checker == "spheres" and fcl.digest() != SMALL.digest()
    collect(fcl, tmp_path, backend="serial", progress=False)
    ours = [p for item in iter_paths(tmp_path) for p in item.paths]
    theirs = [p for item in iter_paths(root) for p in item.paths]
    assert len(ours) == len(theirs) == 6
    for a, b in zip(ours, theirs):
        np.testing.assert_array_equal(a, b)


def test_interrupted_run_resumes_to_the_same_data(reference, tmp_path):
    root, manifest = reference
    cmd = [sys.executable, "-m", "simpnet.cli", "collect", "--out", str(tmp_path), "--family", "simple",
           "--workspaces", "1", "--paths", "6", "--shard-size", "2", "--seed", "3",
           "--planner", "rrt-star", "--min-iterations", "50", "--max-iterations", "3000",
           "--time-limit", "5", "--workers", "1"]
    env = dict(os.environ)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    deadline = time.time() + 60
    while time.time() < deadline and not list((tmp_path / "shards").glob("*.npz")):
        time.sleep(0.02)
    proc.kill()
    proc.wait()
    done_before = len(list((tmp_path / "shards").glob("*.npz")))
    assert done_before >= 1
    # A shard cut off mid-write would be a temporary file: never a truncated .npz.
    for f in (tmp_path / "shards").glob("*.npz"):
        read_shard(f)
    result = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr
    assert shard_bytes(tmp_path) == shard_bytes(root)
    resumed = load_manifest(tmp_path)
    assert resumed["complete"] and resumed["paths"] == manifest["paths"]
    assert [e["sha256"] for e in resumed["shards"]] == [e["sha256"] for e in manifest["shards"]]
    assert not list(tmp_path.rglob("*.tmp"))


def test_an_interrupt_just_after_a_shard_is_written_keeps_it_in_the_manifest(reference, tmp_path,
                                                                           monkeypatch):
    # The race CI hit once: a shard reached its file name as Ctrl-C came, before its entry was
    # recorded. The manifest must list every finished shard on disk all the same.
    import importlib

    collect_module = importlib.import_module("simpnet.data.collect")

    root, _ = reference
    real = collect_module.shard_io.write_shard
    calls = []

    def write_then_interrupt(*args, **kwargs):
        sha = real(*args, **kwargs)
        calls.append(sha)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return sha

    monkeypatch.setattr(collect_module.shard_io, "write_shard", write_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        collect(SMALL, tmp_path, backend="serial", progress=False)
    on_disk = sorted(p.name for p in (tmp_path / "shards").glob("*.npz"))
    listed = load_manifest(tmp_path)
    assert len(on_disk) == 2 and sorted(e["file"] for e in listed["shards"]) == on_disk
    assert not listed["complete"] and listed["paths"] == 4
    monkeypatch.setattr(collect_module.shard_io, "write_shard", real)
    assert collect(SMALL, tmp_path, backend="serial", progress=False)["complete"]
    assert shard_bytes(tmp_path) == shard_bytes(root)


def test_corrupt_shard_is_collected_again(reference, tmp_path):
    root, _ = reference
    collect(SMALL, tmp_path, backend="serial", progress=False)
    victim = sorted((tmp_path / "shards").glob("*.npz"))[1]
    victim.write_bytes(victim.read_bytes()[:100])
    collect(SMALL, tmp_path, backend="serial", progress=False)
    assert shard_bytes(tmp_path) == shard_bytes(root)


def test_other_settings_are_refused(reference, tmp_path):
    collect(SMALL, tmp_path, backend="serial", progress=False)
    other = CollectConfig(families=("simple",), workspace_seeds=(0,), paths_per_workspace=6,
                          shard_size=2, seed=4, oracle=ORACLE)
    with pytest.raises(ValueError, match="other settings"):
        collect(other, tmp_path, backend="serial", progress=False)


def test_ray_backend_gives_the_same_data(reference, tmp_path):
    ray = pytest.importorskip("ray")
    root, _ = reference
    try:
        collect(SMALL, tmp_path, backend="ray", workers=2, progress=False)
    finally:
        ray.shutdown()
    assert shard_bytes(tmp_path) == shard_bytes(root)


@pytest.mark.parametrize("kwargs, message", [
    ({"families": ("nope",)}, "families"),
    ({"paths_per_workspace": 0}, "paths_per_workspace"),
    ({"oracle": OracleConfig(planner="prm")}, "oracle.planner"),
    ({"oracle": OracleConfig(min_iterations=10, max_iterations=5)}, "min_iterations"),
    ({"oracle": OracleConfig(checker="bullet")}, "oracle.checker"),
])
def test_bad_settings(kwargs, message):
    with pytest.raises(ValueError, match=message):
        CollectConfig(**kwargs)


def test_bad_backend(tmp_path):
    with pytest.raises(ValueError, match="backend"):
        collect(SMALL, tmp_path, backend="threads")


def test_unseen_workspace_seeds_are_refused():
    """Seeds 0..999 are training workspaces (0..9 the paper's ten); collecting on seed 1000
    (``--workspaces 1001``) would train on an unseen test workspace."""
    with pytest.raises(ValueError, match=r"workspace_seeds: expected training workspaces, seeds 0..999; \[1000\]"):
        CollectConfig(workspace_seeds=tuple(range(1001)))
    with pytest.raises(ValueError, match="workspace_seeds"):
        CollectConfig(workspace_seeds=(1000,))
    cmd = [sys.executable, "-m", "simpnet.cli", "collect", "--workspaces", "1001", "--out", "unused"]
    result = subprocess.run(cmd, capture_output=True, text=True)
    assert result.returncode == 2 and "workspace_seeds" in result.stderr


def test_a_wider_data_set_spreads_its_paths_over_more_training_workspaces():
    wide = CollectConfig(families=("complex",), workspace_seeds=tuple(range(100)), paths_per_workspace=100)
    assert wide.command("data/oracle-wide") == ("simpnet collect --out data/oracle-wide --family complex "
                                                "--workspaces 100 --paths 100")
    assert wide.digest() != CollectConfig(families=("complex",), paths_per_workspace=100).digest()


@pytest.mark.parametrize("name", ["../../evil.npz", "/tmp/evil.npz", ".."])
def test_a_manifest_naming_a_file_outside_the_data_set_is_refused(reference, tmp_path, name):
    root, _ = reference
    copy = tmp_path / "data"
    (copy / "shards").mkdir(parents=True)
    manifest = json.loads((root / "manifest.json").read_text())
    manifest["shards"][0]["file"] = name
    (copy / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match=r"manifest\['shards'\]\[0\]\['file'\]"):
        list(iter_paths(copy))


def test_the_recorded_command_collects_the_same_settings(reference, tmp_path):
    # What a model card names as its data's command: run through the CLI, it must collect the
    # manifest's settings (the same digest), not a default data set.
    import shlex

    from typer.testing import CliRunner

    from simpnet.cli import app

    root, _ = reference
    command = SMALL.command(tmp_path / "again")
    assert command.startswith("simpnet collect --out ") and "--family simple" in command
    assert "--paths 6" in command and "--min-iterations 50" in command and "--learner" not in command
    result = CliRunner().invoke(app, shlex.split(command)[1:] + ["--backend", "serial"])
    assert result.exit_code == 0, result.output
    assert load_manifest(tmp_path / "again")["config_digest"] == SMALL.digest()
    assert shard_bytes(tmp_path / "again") == shard_bytes(root)
    assert CollectConfig().command("data/oracle") == "simpnet collect --out data/oracle"


@pytest.mark.parametrize("kwargs, message", [
    ({"workspace_seeds": (1, 2)}, "workspace_seeds"),
    ({"oracle": OracleConfig(resolution=0.01)}, "oracle.resolution"),
])
def test_a_command_line_cannot_name_every_setting(kwargs, message):
    with pytest.raises(ValueError, match=message):
        CollectConfig(**kwargs).command("data/x")
