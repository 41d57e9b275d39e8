"""Hostile input, round two (issue 17): bounded work, files not clobbered, sizes from files
bounded, CLI errors as one line. Each case failed (or hung, or ate memory) before its fix."""

import json
import os
import subprocess
import sys
import time
import zipfile

import numpy as np
import pytest

import simpnet
from simpnet import _core, neural, workspaces
from simpnet.learn import export, make_synthetic_dataset, train
from simpnet.learn.config import Config

Q0 = np.array([0.0, -1.2, 1.0, -1.4, -1.5, 0.0])


@pytest.fixture(scope="module")
def checker():
    return simpnet.CollisionChecker(simpnet.Robot.ur5e(), workspaces.generate("complex", 1000))


def toward(f, q, t, *rest):
    return t


# --- item 6: bounded work ------------------------------------------------------------------------

@pytest.mark.parametrize("planner", ["rrt-connect", "rrt-star", "simpnet"])
def test_a_microscopic_resolution_is_refused_before_planning(checker, planner):
    start = time.perf_counter()
    with pytest.raises(ValueError, match=r"resolution: expected a finite value >= 0.0001 rad, got 1e-06"):
        simpnet.plan(Q0, Q0 + 0.3, checker, planner, time_limit=1, resolution=1e-6)
    assert time.perf_counter() - start < 1.0  # refused, not run for 9-53 s


def test_check_motion_with_a_nanometre_step_is_refused(checker):
    with pytest.raises(ValueError, match="resolution"):
        checker.check_motion(Q0, Q0 + 0.1, 1e-9)
    with pytest.raises(ValueError, match="resolution"):
        simpnet.segment_steps(0.1, 1e-9)


def test_a_million_proposals_is_refused_before_allocating(checker):
    with pytest.raises(ValueError, match=r"proposals: expected an integer in \[1, 1024\], got 1000000"):
        _core.plan_neural(checker, Q0, Q0, toward, feature_kind="none", proposals=10**6)


# --- item 9: small ones --------------------------------------------------------------------------

def test_option_values_are_converted_once_with_the_field_named(checker):
    with pytest.raises(ValueError, match="replan_resolutions: expected a sequence of numbers, got str"):
        _core.NeuralPlannerOptions(replan_resolutions="123")
    with pytest.raises(ValueError, match=r"obstacles: row 0 has a size \(L, W, H\) <= 0"):
        _core.plan_neural(checker, Q0, Q0 + 0.1, toward, feature_kind="none",
                          obstacles=np.array([[0.5, 0, 0.3, 0.1, -0.2, 0.1]]))
    with pytest.raises(ValueError, match="model: expected a sampler file path"):
        simpnet.plan(Q0, Q0 + 0.1, checker, "simpnet", model=123)
    with pytest.raises(ValueError, match="try_direct: expected True or False"):
        _core.NeuralPlannerOptions(try_direct=1)
    # numpy scalars are numbers for every planner alike
    assert _core.NeuralPlannerOptions(time_limit=np.float32(1)).time_limit == 1.0
    r = simpnet.plan(Q0, Q0 + 0.1, checker, "rrt-connect", time_limit=np.float32(1), seed=np.int64(3))
    assert r.status in ("solved", "invalid_start", "invalid_goal")


def test_scene_json_refuses_unknown_keys_and_boolean_sizes():
    box = {"type": "box", "center": [0.5, 0, 0.3], "size": [0.1, 0.1, 0.1]}
    assert len(simpnet.Scene.from_dict({"obstacles": [box]})) == 1
    with pytest.raises(ValueError, match=r"unknown keys \['quat'\]"):
        simpnet.Scene.from_dict({"obstacles": [{**box, "quat": [0, 0, 0.38, 0.92]}]})
    with pytest.raises(ValueError, match=r"\['size'\]: expected numbers"):
        simpnet.Scene.from_dict({"obstacles": [{**box, "size": [True, 0.1, 0.1]}]})
    with pytest.raises(ValueError, match="radius"):
        simpnet.Scene.from_dict({"obstacles": [{"type": "sphere", "center": [0, 0, 1], "radius": True}]})
    with pytest.raises(ValueError, match=r"data: unknown keys \['obstacle'\]"):
        simpnet.Scene.from_dict({"obstacles": [], "obstacle": []})


def test_a_checker_returns_the_one_scene_type(checker):
    scene = checker.scene
    assert type(scene) is simpnet.Scene
    assert simpnet.Scene.from_dict(scene.to_dict()) == scene


# --- item 3: sizes read from a file are bounded --------------------------------------------------


@pytest.mark.parametrize("key, value", [("max_obstacles", 1_000_000_000), ("max_obstacles", 2**31),
                                        ("dof", 10**6), ("dof", 2**40)])
def test_sampler_metadata_sizes_are_bounded(tmp_path, key, value):
    torch = pytest.importorskip("torch")

    class Step(torch.nn.Module):
        def forward(self, f, q, t, o, m):
            return t

    good = neural.save_sampler(Step(), tmp_path / "good.pt",
                               neural.SamplerMetadata(planner="mpnet", feature_kind="none", dof=6))
    # Rewrite simpnet.json inside the archive with the hostile size (a 2 KB file).
    bad = tmp_path / "bad.pt"
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(bad, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename.endswith("extra/simpnet.json"):
                meta = json.loads(data)
                meta[key] = value
                data = json.dumps(meta).encode()
            dst.writestr(info, data)
    with pytest.raises(ValueError, match=rf"metadata\['{key}'\]: expected an integer in \[\d+, \d+\]"):
        neural.TorchSampler(bad)


# --- item 4: nothing a user saved is clobbered ---------------------------------------------------

@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    base = tmp_path_factory.mktemp("hostile-train")
    data = make_synthetic_dataset(base / "data", families=("simple",), workspace_seeds=(0,),
                                  paths_per_workspace=8, shard_size=8)
    config = Config.from_dict({"model": {"kind": "mpnet"}, "data": {"root": str(data), "max_paths": 8},
                               "train": {"epochs": 1, "batch_size": 32, "max_steps_per_epoch": 1,
                                         "progress": False}})
    return train(config, out_dir=base / "run")


def test_export_never_writes_over_a_checkpoint(trained, tmp_path):
    best = trained.best_checkpoint
    before = best.read_bytes()
    with pytest.raises(ValueError, match="out: .* is the checkpoint being exported"):
        export(best, best)
    resume = best.parent / "checkpoint.pt"
    kept = resume.read_bytes()
    with pytest.raises(ValueError, match="exists and is not a sampler file"):
        export(best, resume)
    assert best.read_bytes() == before and resume.read_bytes() == kept
    out = export(best, tmp_path / "sampler.pt")
    with pytest.raises(FileExistsError, match="pass --force"):
        export(best, out)
    assert export(best, out, overwrite=True) == out


def _cli(*args, cwd=None):
    env = {**os.environ, "PYTHONWARNINGS": "ignore::DeprecationWarning"}
    return subprocess.run([sys.executable, "-m", "simpnet.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=300, env=env, cwd=cwd)


def test_cli_export_and_train_refuse_to_clobber(trained, tmp_path):
    resume = trained.best_checkpoint.parent / "checkpoint.pt"
    kept = resume.read_bytes()
    r = _cli("export", trained.best_checkpoint, resume)
    assert r.returncode == 2 and "not a sampler file" in r.stderr and "Traceback" not in r.stderr
    r = _cli("train", "--smoke", "--out-dir", resume.parent, "--export", resume)
    assert r.returncode == 2 and "not a sampler file" in r.stderr
    assert resume.read_bytes() == kept


def test_cli_plan_output_checked_before_planning_and_not_overwritten(tmp_path):
    empty = tmp_path / "empty.json"
    simpnet.Scene().save(empty)
    args = ["plan", "--start", ",".join(map(str, Q0)), "--goal", ",".join(map(str, Q0 + 0.2)),
            "--time-limit", "1", "--scene", empty]
    r = _cli(*args, "--output", tmp_path / "missing" / "path.json")
    assert r.returncode == 2 and "does not exist" in r.stderr and "status" not in r.stdout
    existing = tmp_path / "path.json"
    existing.write_text("mine")
    r = _cli(*args, "--output", existing)
    assert r.returncode == 2 and "pass --force" in r.stderr and existing.read_text() == "mine"
    r = _cli(*args, "--output", existing, "--force")
    assert r.returncode == 0 and json.loads(existing.read_text())["status"] == "solved"


def test_cli_errors_are_one_line_unless_debug(tmp_path):
    r = _cli("plan", "--start", "0,0", "--goal", "0,0")
    assert r.returncode == 2 and r.stderr.strip() == "error: start: expected shape (6,), got (2,)"
    r = _cli("--debug", "plan", "--start", "0,0", "--goal", "0,0")
    assert r.returncode != 0 and "Traceback" in r.stderr


# --- item 6: Ctrl-C reaches long calls ------------------------------------------------------------

_LONG_CALLS = {
    "rrt-star": "simpnet.plan(Q0, Q1, checker, 'rrt-star', time_limit=30)",
    # A box on the pan's circle (opposite the tool) blocks the connection, so the planner steps
    # until its time limit: the free pan is decided in milliseconds since the certificates.
    "neural": "_core.plan_neural(blocked, Q0, Q1, lambda f, q, t, *a: q, feature_kind='none', "
              "try_direct=False, max_steps=10**9, time_limit=30, resolution=1e-4)",
    # FCL: the spheres backend's clearance certificates decide this free pan in milliseconds
    # (its stop polling is tested in C++, tests/cpp/test_certify.cpp).
    "check-motion": "simpnet.CollisionChecker(robot, simpnet.Scene(), backend='fcl').check_motion(Q0, Q1, 1e-4)",
}


@pytest.mark.parametrize("call", sorted(_LONG_CALLS))
def test_ctrl_c_ends_a_long_call_promptly(tmp_path, call):
    """SIGINT during a 30 s call raises KeyboardInterrupt within a second, not at the end."""
    import signal

    script = tmp_path / "long.py"
    script.write_text(
        "import sys, time, numpy as np, simpnet\nfrom simpnet import _core\n"
        "robot = simpnet.Robot.ur5e()\n"
        "robot.set_bounds(np.full(6, -1000.0), np.full(6, 1000.0))\n"
        "checker = simpnet.CollisionChecker(robot, simpnet.Scene())\n"
        "Q0 = np.array([0.0, -1.2, 1.0, -1.4, -1.5, 0.0]); Q1 = Q0 + [900, 0, 0, 0, 0, 0]\n"
        "assert checker.is_valid(Q0) and checker.is_valid(Q1)\n"
        "tool = robot.ee_position(Q0); scene = simpnet.Scene()\n"
        "scene.add_box([-tool[0], -tool[1], tool[2]], [0.1, 0.1, 0.1])\n"
        "blocked = simpnet.CollisionChecker(robot, scene)\n"
        "assert blocked.is_valid(Q0) and blocked.is_valid(Q1) and not blocked.check_motion(Q0, Q1, 1e-4)\n"
        "print('ready', flush=True)\n"
        "try:\n"
        f"    {_LONG_CALLS[call]}\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True); sys.exit(7)\n"
        "print('finished', flush=True)\n")
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=20)
    assert proc.returncode == 7 and "interrupted" in out
    assert time.perf_counter() - sent < 3.0
