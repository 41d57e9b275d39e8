"""DAgger (issue 16): `simpnet collect --learner`, training on extra data sets, scripts/dagger.py."""

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

import simpnet
from simpnet import _core, workspaces
from simpnet.data import CollectConfig, OracleConfig, collect, read_shard
from simpnet.data.collect import _query_seed, plan_shards
from simpnet.data.dagger import Learner, LearnerConfig
from simpnet.learn.config import Config, DataConfig
from simpnet.learn.dataset import data_hash, load_dataset

torch.set_num_threads(1)
ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "models" / "simpnet-complex.pt"
ORACLE = OracleConfig(planner="rrt-star", min_iterations=50, max_iterations=3000, time_limit=5.0)
BASE = CollectConfig(families=("complex",), workspace_seeds=(0,), paths_per_workspace=4, shard_size=2,
                     seed=5, oracle=ORACLE)
# A learner out of time at once: every query it cannot join directly goes to the oracle.
HOPELESS = LearnerConfig(str(MODEL), time_limit=1e-9)


def learner_config(learner: LearnerConfig = LearnerConfig(str(MODEL)), queries: int = 12) -> CollectConfig:
    return dataclasses.replace(BASE, paths_per_workspace=queries, shard_size=6, seed=1, learner=learner)


@pytest.fixture(scope="module")
def base_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("base")
    collect(BASE, root, backend="serial", progress=False)
    return root


@pytest.fixture(scope="module")
def learner_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("learner")
    return root, collect(learner_config(), root, backend="serial", progress=False)


def test_a_learner_collection_keeps_the_oracle_paths_of_exactly_the_models_failures(learner_root):
    root, manifest = learner_root
    config = learner_config()
    assert manifest["complete"] and manifest["learner_queries"] == 12
    assert manifest["learner_failures"] == sum(e["learner_failures"] for e in manifest["shards"])
    assert manifest["learner_success"] == pytest.approx(1 - manifest["learner_failures"] / 12)
    robot = config.load_robot()
    scene = workspaces.generate("complex", 0)
    checker = simpnet.CollisionChecker(robot, scene)
    learner = Learner(config.learner, checker, scene)
    for spec, entry in zip(plan_shards(config), manifest["shards"]):
        shard = read_shard(root / "shards" / entry["file"])
        assert shard.attempted == spec.n_paths == 6 and shard.meta["learner_failures"] == entry["learner_failures"]
        # Replay the shard's seeded queries: the stored ones are the model's failures, in order.
        qseed = _query_seed(config, spec)
        candidates = workspaces.sample_queries(robot, scene, 12, qseed, checker=checker)[:6]
        failed = [(s, g) for i, (s, g) in enumerate(candidates) if not learner.solves(s, g, (qseed + i) % 2**32)]
        assert len(failed) == entry["learner_failures"] >= len(shard.paths)
        stored = [tuple(map(tuple, q)) for q in shard.queries]
        assert set(stored) <= {(tuple(s), tuple(g)) for s, g in failed}
        for (start, goal), path in zip(shard.queries, shard.paths):
            np.testing.assert_array_equal(path[0], start)
            np.testing.assert_array_equal(path[-1], goal)
            assert checker.check_path(path, ORACLE.resolution)


def test_a_learner_out_of_time_sends_most_queries_to_the_oracle(tmp_path):
    manifest = collect(learner_config(HOPELESS, queries=6), tmp_path, backend="serial", progress=False)
    assert manifest["learner_failures"] >= 4 and manifest["learner_success"] <= 2 / 6
    assert 0 < manifest["paths"] <= manifest["learner_failures"]


def test_learner_collections_are_seeded_resumable_and_keyed_by_the_model(learner_root, tmp_path):
    root, manifest = learner_root
    config = learner_config()
    again = collect(config, tmp_path / "again", backend="process", workers=2, progress=False)
    assert [e["sha256"] for e in again["shards"]] == [e["sha256"] for e in manifest["shards"]]
    # Its queries are a stream of their own, not the base data set's of the same seed.
    plain = dataclasses.replace(config, learner=LearnerConfig())
    spec = plan_shards(config)[0]
    assert _query_seed(config, spec) != _query_seed(plain, spec)
    # The model's contents are part of the settings: another model is another data set.
    other = tmp_path / "other.pt"
    other.write_bytes(MODEL.read_bytes() + b"\0")
    changed = dataclasses.replace(config, learner=LearnerConfig(str(other)))
    assert changed.digest() != config.digest()
    with pytest.raises(ValueError, match="other settings"):
        collect(changed, root, backend="serial", progress=False)
    # A plain collection's settings (and so its digest) do not mention the learner.
    assert "learner" not in BASE.to_dict() and "learner" in config.to_dict()


def test_the_learner_plans_with_the_sampler_its_settings_pin(monkeypatch):
    """encoder_dropout: the paper's sampler unless the settings say otherwise (what the learner
    collections before simpnet.plan's default changed planned with), so a collection repeated after
    a library default changes plans as the stored one did; the default leaves the digest as it was."""
    import simpnet.planning

    seen = []
    monkeypatch.setattr(simpnet.planning, "plan", lambda *a, **k: seen.append(k) or _core.PlanResult())
    scene = workspaces.generate("complex", 0)
    checker = simpnet.CollisionChecker(BASE.load_robot(), scene)
    for learner, expected in ((LearnerConfig(str(MODEL)), True), (LearnerConfig(str(MODEL), encoder_dropout=False), False)):
        Learner(learner, checker, scene).solves(np.zeros(6), np.ones(6), 1)
        assert seen[-1]["encoder_dropout"] is expected
        assert seen[-1]["replan_attempts"] == 5  # SPEC's rounds, as every stored collection planned
    pinned = learner_config()
    assert "encoder_dropout" not in pinned.to_dict()["learner"]
    without = learner_config(LearnerConfig(str(MODEL), encoder_dropout=False))
    assert without.to_dict()["learner"]["encoder_dropout"] is False and without.digest() != pinned.digest()
    assert "--learner-no-encoder-dropout" in without.command("out") and "encoder" not in pinned.command("out")
    with pytest.raises(ValueError, match="learner.encoder_dropout"):
        LearnerConfig(str(MODEL), encoder_dropout="no")


@pytest.mark.parametrize("kwargs, error, message", [
    ({"model": "no/such/model.pt"}, FileNotFoundError, "learner.model"),
    ({"model": str(ROOT / "README.md")}, ValueError, "learner.model"),
    ({"model": str(MODEL), "time_limit": 0.0}, ValueError, "learner.time_limit"),
])
def test_bad_learner_settings(kwargs, error, message):
    with pytest.raises(error, match=message):
        LearnerConfig(**kwargs)


def test_training_data_joins_extra_roots(robot, base_root, tmp_path):
    hopeless = tmp_path / "round-1"
    collect(learner_config(HOPELESS, queries=6), hopeless, backend="serial", progress=False)
    alone = load_dataset(DataConfig(root=str(base_root), val_fraction=0.0), "full", robot)
    extra = load_dataset(DataConfig(root=str(hopeless), val_fraction=0.0), "full", robot)
    both = load_dataset(DataConfig(root=str(base_root), extra_roots=(str(hopeless),), val_fraction=0.0),
                        "full", robot)
    assert len(both.train) == len(alone.train) + len(extra.train) > len(alone.train)
    assert both.data_hash not in (alone.data_hash, extra.data_hash)
    assert data_hash(DataConfig(root=str(base_root))) == alone.data_hash
    with pytest.raises(FileNotFoundError, match=r"data.extra_roots\[0\]"):
        load_dataset(DataConfig(root=str(base_root), extra_roots=(str(tmp_path / "none"),)), "full", robot)
    with pytest.raises(ValueError, match="extra_roots"):
        DataConfig(extra_roots=(str(hopeless),))
    config = Config.from_dict({"data": {"root": str(base_root), "extra_roots": [str(hopeless)]}})
    assert Config.from_dict(config.to_dict()).data.extra_roots == (str(hopeless),)


def test_an_extra_root_of_another_robot_is_refused(robot, base_root, tmp_path):
    other = tmp_path / "panda"
    collect(CollectConfig(families=("simple",), workspace_seeds=(0,), paths_per_workspace=1, shard_size=1,
                          oracle=ORACLE, robot="panda"), other, backend="serial", progress=False)
    with pytest.raises(ValueError, match=r"extra_roots\[0\].*another robot"):
        load_dataset(DataConfig(root=str(base_root), extra_roots=(str(other),)), "full", robot)


def test_cli_collect_with_a_learner(tmp_path):
    from typer.testing import CliRunner

    from simpnet.cli import app

    result = CliRunner().invoke(app, ["collect", "--out", str(tmp_path), "--family", "complex", "--workspaces", "1",
                                      "--paths", "2", "--shard-size", "2", "--max-iterations", "3000",
                                      "--min-iterations", "50", "--learner", str(MODEL), "--workers", "1"])
    assert result.exit_code == 0, result.output
    assert "learner:" in result.output and "of 2 queries failed" in result.output
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["config"]["learner"]["model"] == str(MODEL) and manifest["learner_queries"] == 2


def test_dagger_script_runs_a_round_end_to_end(base_root, tmp_path):
    """scripts/dagger.py at toy size: a tiny model, one round of 2 queries, a 4-query check."""
    from simpnet.learn import export, train

    config = tmp_path / "tiny.toml"
    config.write_text(Config.from_dict({
        "model": {"kind": "simpnet"}, "data": {"root": str(base_root), "families": ["complex"]},
        "train": {"epochs": 1, "batch_size": 16, "max_steps_per_epoch": 2, "progress": False}}).to_toml())
    base = export(train(config, out_dir=tmp_path / "base-run").best_checkpoint, tmp_path / "base.pt")
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "dagger.py"), "tiny", "--config", str(config),
                          "--base", str(base), "--work", str(tmp_path), "--rounds", "1", "--queries", "2",
                          "--workers", "1", "--check-queries", "4", "--ship", "--models", str(tmp_path)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    rounds = json.loads((tmp_path / "runs" / "tiny-dagger" / "dagger.json").read_text())
    assert [r["round"] for r in rounds] == [0, 1]
    assert rounds[1]["extra_roots"] == ["data/dagger/tiny/round-1"] and (tmp_path / "runs" / "tiny-dagger-r1" / "model.pt").is_file()
    for r in rounds:
        assert r["next_queries"]["queries"] == 2 and r["planning"]["queries"] == 4
    assert rounds[1]["next_queries"]["data"] == "data/dagger/tiny/round-2"
    assert "round 1: training-workspace queries solved" in run.stdout
    # --ship: the last round's model with its card, which names both commands and the rounds.
    card = (tmp_path / "tiny.md").read_text()
    info = json.loads((tmp_path / "tiny.json").read_text())
    assert (tmp_path / "tiny.pt").is_file() and (tmp_path / "tiny.simpnet").is_file()
    assert info["train"]["extra_roots"] == ["data/dagger/tiny/round-1"] and len(info["dagger"]["rounds"]) == 2
    assert "## DAgger rounds" in card and "python scripts/dagger.py tiny" in card and "--ship" not in card
    # Run again, it resumes: the round's export is kept (the next round's data set is keyed by its
    # bytes; an export at another commit would refuse that data set).
    exported = tmp_path / "runs" / "tiny-dagger-r1" / "model.pt"
    before = exported.stat().st_mtime_ns
    again = subprocess.run(run.args, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr[-3000:]
    assert exported.stat().st_mtime_ns == before
    # The shipped card of the resumed run times the training from the checkpoint, not this call.
    runs = json.loads((tmp_path / "tiny.json").read_text())["train"]["runs"]
    assert [r.get("from") for r in runs] == ["checkpoint history"] and runs[0]["epochs"] == 1
