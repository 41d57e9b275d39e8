"""Another robot end to end through the CLI (README "Your robot"): the shipped 7-joint Panda
(simpnet/robots/panda.urdf) through collect -> train -> plan at toy size, the robot record in
the data set and the model, and a model refused on a robot it was not trained for."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

import simpnet
from simpnet import robot_spec, workspaces
from simpnet._provenance import sha256_file
from simpnet.cli import app
from simpnet.data import CollectConfig, load_manifest
from simpnet.learn import read_metadata
from simpnet.learn.features import node_features_batch
from simpnet.neural import TorchSampler

PANDA = robot_spec.shipped_urdf("panda")
PANDA_JOINTS = [f"panda_joint{i}" for i in range(1, 8)]
#: The unseen workspace the plan step uses.
FAMILY, SEED = "simple", 1000


def invoke(*args: str) -> str:
    result = CliRunner().invoke(app, [str(a) for a in args])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    assert result.exit_code == 0, result.output
    return result.output


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory):
    """collect (one workspace of each family x 6 RRTConnect paths: the concat encoder then reads
    the complex family's 7 boxes) -> train --smoke (2 epochs) --export."""
    root = tmp_path_factory.mktemp("your_robot")
    data, run, model = root / "data", root / "run", root / "panda.pt"
    invoke("collect", "--robot", PANDA, "--out", data, "--family", "simple", "--family", "complex", "--workspaces", 1,
           "--paths", 6, "--shard-size", 6, "--planner", "rrt-connect", "--min-iterations", 1,
           "--max-iterations", 5000, "--time-limit", 2.0, "--backend", "serial")
    summary = invoke("train", "--smoke", "--data", data, "--out-dir", run, "--device", "cpu",
                     "--export", model)
    return {"data": data, "model": model, "summary": json.loads(summary.strip().splitlines()[-1])}


def test_the_data_set_records_its_robot(pipeline):
    manifest = load_manifest(pipeline["data"])
    record = manifest["robot"]
    assert record["name"] == "panda" and record["dof"] == 7 and record["joint_names"] == PANDA_JOINTS
    assert record["urdf_sha256"] == sha256_file(PANDA) and record["spec"] == str(PANDA)
    assert manifest["paths"] == 12 and manifest["config"]["robot"] == str(PANDA)


def test_the_model_is_sized_from_the_robots_joints(pipeline):
    meta = read_metadata(pipeline["model"])
    assert meta["simpnet"]["dof"] == 7 and meta["simpnet"]["robot"] == "panda"
    assert meta["simpnet"]["robot_sha256"] == sha256_file(PANDA)
    assert meta["training"]["joint_names"] == PANDA_JOINTS
    sampler = TorchSampler(pipeline["model"], dropout=False)
    assert tuple(sampler.module.joint_embedding.shape)[0] == 7  # one graph node per joint
    robot = robot_spec.load_robot(PANDA)
    q = np.random.default_rng(0).uniform(robot.lower, robot.upper, (5, 7)).astype(np.float32)
    goal = q[::-1].copy()
    features = node_features_batch(robot, q, goal, "full")
    assert features.shape == (5, 7, 16)
    assert sampler.max_obstacles == 7  # the complex family's boxes
    boxes = np.zeros((5, 7, 6), np.float32)
    boxes[:] = workspaces.network_boxes(workspaces.generate("complex", SEED))
    out = sampler(features, q, goal, boxes, np.ones(boxes.shape[:2], bool))
    assert out.shape == (5, 7) and np.isfinite(out).all()


def test_plan_on_the_robot_returns_a_valid_path(pipeline, tmp_path):
    robot = robot_spec.load_robot(PANDA)
    scene = workspaces.generate(FAMILY, SEED)
    checker = simpnet.CollisionChecker(robot, scene)
    queries = workspaces.sample_queries(robot, scene, 40, seed=7, checker=checker)
    hard = workspaces.hard_mask(checker, queries)
    assert hard.any()
    start, goal = queries[np.flatnonzero(hard)[0]]
    out = tmp_path / "path.json"
    printed = invoke("plan", "--robot", PANDA, "--planner", "simpnet", "--model", pipeline["model"],
                     "--family", FAMILY, "--seed", SEED, "--fallback", "--plan-seed", 3,
                     "--start", ",".join(map(repr, start.tolist())), "--goal", ",".join(map(repr, goal.tolist())),
                     "--output", out, "--picture", tmp_path / "plan.png")
    summary = json.loads(printed)
    assert (tmp_path / "plan.png").stat().st_size > 0  # drawn with the Panda's links
    assert summary["status"] == "solved"
    path = np.asarray(json.loads(out.read_text())["path"])
    assert path.shape[1] == 7 and len(path) >= 3  # the direct segment collides
    np.testing.assert_allclose(path[0], start, atol=1e-9)
    np.testing.assert_allclose(path[-1], goal, atol=1e-9)
    # Valid at the resolution it was planned and checked at (the CLI's default).
    assert checker.check_path(path, simpnet._core.NeuralPlannerOptions().resolution)
    # The 7-joint network was asked (at toy size its proposals rarely finish a hard query; the
    # fallback then does, on the same checker).
    assert summary["stats"]["network_calls"] > 0


def test_demo_on_the_robot(pipeline, tmp_path):
    printed = invoke("demo", "--robot", PANDA, "--model", pipeline["model"], "--queries", 2,
                     "--time-limit", 0.5, "--no-pictures", "--out", tmp_path)
    assert "panda (7 joints) in unseen complex workspace seed 1000" in printed
    record = json.loads((tmp_path / "demo.json").read_text())
    assert len(record["queries"]) == 2
    assert all(len(q["start"]) == 7 for q in record["queries"])
    assert record["summary"]["rrt-connect"]["solved"] >= 1


def test_a_model_for_another_robot_is_a_clear_error(pipeline):
    ur5e_start, ur5e_goal = np.zeros(6), np.full(6, 0.2)
    with pytest.raises(ValueError, match=r"trained for robot 'panda', the checker's robot is 'ur5e'; "
                                         r"trained for 7 joints, the robot has 6"):
        invoke("plan", "--planner", "simpnet", "--model", pipeline["model"],
               "--start", ",".join(map(str, ur5e_start)), "--goal", ",".join(map(str, ur5e_goal)))


def test_a_model_for_an_edited_urdf_is_refused(pipeline, tmp_path):
    # Same name and joints, other kinematics: the URDF hash tells them apart.
    edited = tmp_path / "panda_longer.urdf"
    edited.write_text(PANDA.read_text().replace('xyz="0 -0.316 0"', 'xyz="0 -0.35 0"'))
    robot = robot_spec.load_robot(edited)
    checker = simpnet.CollisionChecker(robot, simpnet.Scene())
    with pytest.raises(ValueError, match=r"trained for the URDF with sha256 .*panda_longer.urdf"):
        simpnet.plan(np.full(7, -0.5), np.full(7, -0.2), checker, "simpnet", model=str(pipeline["model"]))


def test_training_refuses_a_robot_other_than_the_data_sets(pipeline, tmp_path):
    with pytest.raises(ValueError, match=r"data set .*: collected with robot 'panda', the configured "
                                         r"robot is 'ur5e'"):
        invoke("train", "--smoke", "--data", pipeline["data"], "--robot", "ur5e",
               "--out-dir", tmp_path / "run", "--device", "cpu")


def test_the_ur5e_stays_the_default():
    default = CollectConfig()
    assert "robot" not in default.to_dict() and "srdf" not in default.to_dict()
    assert CollectConfig(robot="ur5e").digest() == default.digest()
    assert CollectConfig(robot=str(PANDA)).digest() != default.digest()
    assert robot_spec.load_robot().name == "ur5e" and robot_spec.spec_of(simpnet.Robot.ur5e()) == "ur5e"


def test_bad_robot_options_are_clear_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"--robot: expected a shipped robot .* no such file 'nope.urdf'"):
        invoke("plan", "--robot", "nope.urdf", "--start", "0", "--goal", "0")
    with pytest.raises(FileNotFoundError, match="srdf: no such file"):
        invoke("collect", "--robot", PANDA, "--srdf", tmp_path / "missing.srdf", "--out", tmp_path / "d")


@pytest.fixture(scope="module")
def panda_models(pipeline, tmp_path_factory):
    """A models folder holding the Panda's model as the general SIMPNet model."""
    import shutil

    folder = tmp_path_factory.mktemp("panda_models")
    shutil.copy(pipeline["model"], folder / "simpnet.pt")
    shutil.copy(pipeline["model"].with_suffix(".simpnet"), folder / "simpnet.simpnet")
    return folder


def test_eval_on_the_robot(panda_models, tmp_path):
    from simpnet import eval as ev
    from simpnet.eval.records import load_runs
    from simpnet.eval.suites import Suite, load_suite

    arm = robot_spec.load_robot(PANDA)
    built = load_suite("paper", robot=arm)
    assert built.name == "paper-panda"
    assert all(env.query_set.robot == "panda" and env.query_set.queries.shape[-1] == 7
               for env in built.environments)
    toy = Suite(built.name, "toy", built.environments[:1]).subset(2)
    run_dir = ev.run_eval(toy, planners=["simpnet", "rrt-connect-1s"], out_dir=tmp_path, workers=0,
                          models_dir=panda_models, progress=False, robot=PANDA, report=False,
                          config=ev.EvalConfig(neural_time_limit=0.3, fixed_budget=0.2))
    runs = load_runs(run_dir)
    assert {r["variant"] for r in runs} == {"simpnet", "rrt-connect-1s"} and len(runs) == 4
    assert all(r["error"] is None and r["valid"] is not False for r in runs)
    assert all(r["solved"] for r in runs if r["variant"] == "rrt-connect-1s")


def test_eval_refuses_models_of_another_robot(panda_models, tmp_path):
    with pytest.raises(ValueError, match=r"model .*simpnet.pt: trained for robot 'panda', the "
                                         r"evaluation's robot is 'ur5e'"):
        invoke("eval", "--quick", "--planner", "simpnet", "--models", panda_models, "--out", tmp_path,
               "--no-progress", "--workers", 0)


def test_shipped_robots_by_name():
    panda = robot_spec.load_robot("panda")
    assert panda.dof == 7 and panda.joint_names == PANDA_JOINTS and panda.tip_link == "panda_hand_tcp"
    assert robot_spec.spec_of(panda) == "panda" and robot_spec.resolve_spec("panda") == "panda"
    # Franka's published "ready" pose puts the hand's TCP at (0.307, 0, 0.487) m.
    ready = np.array([0, -np.pi / 4, 0, -3 * np.pi / 4, 0, np.pi / 2, np.pi / 4])
    np.testing.assert_allclose(panda.ee_position(ready), [0.307, 0.0, 0.487], atol=1e-3)
    # Planning bounds: the published limits, within [-pi, pi] (joint 6's 3.7525 is cut to pi).
    np.testing.assert_allclose(panda.lower, [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
    np.testing.assert_allclose(panda.upper, [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, np.pi, 2.8973])
    with pytest.raises(ValueError, match=r"robot: expected one of \('ur5e', 'panda'\)"):
        robot_spec.shipped_urdf("kuka")
