"""simpnet.learn: features, the four sampler networks, data set, training loop, export, DDP."""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

import simpnet
from simpnet import neural
from simpnet.learn import config as cfg
from simpnet.learn.config import Config, DataConfig, ModelConfig
from simpnet.learn.dataset import load_dataset, make_synthetic_dataset
from simpnet.learn.export import export, parity_check, random_inputs, read_metadata
from simpnet.learn.features import feature_count, node_features_batch, reference_node_features
from simpnet.learn.models import build_model, parameter_count
from simpnet.learn.train import load_checkpoint, train

torch.set_num_threads(1)

ROOT = Path(__file__).resolve().parents[2]
KINDS = [("simpnet", "concat"), ("simpnet", "tokens"), ("simpnet-relaxedfk", "concat"), ("mpnet", "concat"),
         ("kg-planner", "corners")]
KIND_IDS = [f"{k}-{e}" for k, e in KINDS]



@pytest.fixture(scope="module")
def data_root(tmp_path_factory):
    return make_synthetic_dataset(tmp_path_factory.mktemp("learn") / "data", families=("simple", "complex"),
                                  workspace_seeds=(0, 1), paths_per_workspace=12, shard_size=6)



def tiny(data_root, kind="simpnet", encoder="", **train_options):
    train_options = {"epochs": 2, "batch_size": 64, "max_steps_per_epoch": 3, "progress": False, **train_options}
    return Config.from_dict({"model": {"kind": kind, "obstacle_encoder": encoder},
                             "data": {"root": str(data_root), "max_paths": 40}, "train": train_options})


# --- features -------------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["full", "relaxed", "none"])
def test_features_equal_reference(robot, seven_urdf, rng, kind):
    for arm in (robot, simpnet.Robot.from_urdf(seven_urdf)):
        q = rng.uniform(-np.pi, np.pi, (50, arm.dof))
        goal = rng.uniform(-np.pi, np.pi, (50, arm.dof))
        got = node_features_batch(arm, q, goal, kind)
        assert got.shape == (50, arm.dof, feature_count(kind)) and got.dtype == np.float32
        np.testing.assert_allclose(got, reference_node_features(arm, q, goal, kind), atol=1e-5)
        # The single-state binding the planner's Python side uses gives the same rows.
        np.testing.assert_allclose(simpnet._core.node_features(arm, q[3], goal[3], kind), got[3], atol=1e-6)


def test_feature_count():
    assert [feature_count(k) for k in ("full", "relaxed", "none")] == [16, 6, 0]
    with pytest.raises(ValueError, match="kind"):
        feature_count("fk")


# --- config ---------------------------------------------------------------------------------

def test_shipped_configs_load():
    files = sorted((ROOT / "configs").glob("*.toml"))
    assert len(files) >= 9
    kinds = {Config.load(f).model.kind for f in files}
    assert kinds == set(cfg.PLANNER_KINDS)


def test_config_round_trip_and_errors(tmp_path):
    c = Config().replace(model={"kind": "mpnet"}, train={"epochs": 3})
    assert c.model.obstacle_encoder == "concat" and c.train.epochs == 3
    path = tmp_path / "c.toml"
    path.write_text(c.to_toml())
    assert Config.load(path) == c
    path.write_text("[train]\nepochs = 3\nepoch = 4\n")
    with pytest.raises(ValueError, match="unknown keys.*epoch"):
        Config.load(path)
    with pytest.raises(ValueError, match="obstacle_encoder"):
        ModelConfig(kind="mpnet", obstacle_encoder="tokens")
    with pytest.raises(ValueError, match="model.kind"):
        ModelConfig(kind="rrt")
    with pytest.raises(FileNotFoundError):
        Config.load(tmp_path / "missing.toml")
    assert ModelConfig(mpnet_width_multiplier=0.5).mpnet_widths[0] == 640
    for bad in (0, 9, 1.5, True):
        with pytest.raises(ValueError, match="model.mp_layers"):
            ModelConfig(mp_layers=bad)
    for bad in (0.0, -0.5, 1.5):
        with pytest.raises(ValueError, match="data.shard_fraction"):
            DataConfig(root="x", shard_fraction=bad)


# --- data set -------------------------------------------------------------------------------

def test_dataset_samples_and_split(robot, data_root):
    from simpnet.data.shards import iter_paths

    paths = [p for entry in iter_paths(data_root) for p in entry.paths]
    d = load_dataset(DataConfig(root=str(data_root)), "full", robot)
    assert len(d.train) + len(d.val) == 2 * sum(len(p) - 1 for p in paths)
    assert d.n_paths[0] + d.n_paths[1] == len(paths) and d.n_paths[1] == math.ceil(0.1 * len(paths))
    assert d.max_obstacles == 7 and d.dof == 6 and d.families == ["simple", "complex"]
    assert d.train.features.dtype == torch.float32 and d.train.features.shape[1:] == (6, 16)
    # Every sample is a step of a path (forward or reversed) towards that path's end.
    def key(*rows):
        return tuple(tuple(np.round(np.asarray(r, np.float64), 4)) for r in rows)

    steps = {key(w[t], w[t + 1], w[-1]) for p in paths for w in (p, p[::-1]) for t in range(len(w) - 1)}
    for i in range(0, len(d.train), 37):
        assert key(d.train.q[i], d.train.q_next[i], d.train.q_target[i]) in steps
    # Features are the C++ ones of (q, q_target).
    np.testing.assert_allclose(d.train.features[:20].numpy(),
                               reference_node_features(robot, d.train.q[:20].double().numpy(),
                                                       d.train.q_target[:20].double().numpy(), "full"), atol=1e-5)
    # Boxes: the simple family's 4 real boxes are padded to 7 slots.
    counts = set(d.train.mask.sum(1).tolist())
    assert counts == {4, 7}
    assert torch.all(d.train.boxes[~d.train.mask] == 0)
    by_shard = load_dataset(DataConfig(root=str(data_root), split="shard", val_fraction=0.25), "none", robot)
    assert not set(by_shard.train.shard.tolist()) & set(by_shard.val.shard.tolist())
    no_reverse = load_dataset(DataConfig(root=str(data_root), reverse_paths=False, val_fraction=0.0), "none", robot)
    assert len(no_reverse.train) == sum(len(p) - 1 for p in paths) and len(no_reverse.val) == 0


def test_shard_fraction_keeps_every_shards_first_paths(robot, data_root):
    """The data-size ablation: every shard (so every workspace) keeps the first share of its paths."""
    from simpnet.data.shards import iter_paths

    shards = [entry.paths for entry in iter_paths(data_root)]
    half = load_dataset(DataConfig(root=str(data_root), shard_fraction=0.5, val_fraction=0.0,
                                   reverse_paths=False), "none", robot)
    kept = [p for paths in shards for p in paths[:round(len(paths) * 0.5)]]
    assert half.n_paths[0] == len(kept) < sum(map(len, shards))
    assert len(half.train) == sum(len(p) - 1 for p in kept)
    assert sorted(set(half.train.shard.tolist())) == list(range(len(shards)))  # no shard dropped
    np.testing.assert_allclose(half.train.q[0].numpy(), kept[0][0], atol=1e-6)


def test_dataset_errors(tmp_path, robot, seven_urdf, data_root):
    with pytest.raises(FileNotFoundError):
        load_dataset(DataConfig(root=str(tmp_path)), "full", robot)
    with pytest.raises(ValueError, match="7 joints"):
        load_dataset(DataConfig(root=str(data_root)), "full", simpnet.Robot.from_urdf(seven_urdf))


def test_data_hash_names_the_data_not_the_run(tmp_path, data_root):
    """The same data collected again (another run time, another key order) keeps its hash;
    a changed shard or setting changes it."""
    import shutil

    from simpnet.learn.dataset import data_hash

    def copy_with(name, edit):
        root = tmp_path / name
        shutil.copytree(data_root, root)
        manifest = json.loads((root / "manifest.json").read_text())
        edit(manifest)
        (root / "manifest.json").write_text(json.dumps(dict(reversed(list(manifest.items()))), indent=3))
        return data_hash(DataConfig(root=str(root)))

    original = data_hash(DataConfig(root=str(data_root)))
    assert copy_with("slower", lambda m: m.update(last_run_seconds=1234.5)) == original
    assert copy_with("shard", lambda m: m["shards"][0].update(sha256="0" * 64)) != original
    assert copy_with("seed", lambda m: m["config"].update(seed=1)) != original


# --- models ---------------------------------------------------------------------------------

@pytest.mark.parametrize("kind,encoder", KINDS, ids=KIND_IDS)
@pytest.mark.parametrize("dof", [6, 7])
def test_models_script_and_shapes(kind, encoder, dof):
    torch.manual_seed(0)
    model = build_model(ModelConfig(kind=kind, obstacle_encoder=encoder), dof, 7)
    scripted = torch.jit.script(model)
    worst = parity_check(model, scripted)
    assert worst <= 1e-5
    inputs = random_inputs(model, 5, model.max_obstacles or 3, torch.Generator().manual_seed(1))
    model.train()
    out = model(*inputs)
    assert out.shape == (5, dof) and out.dtype == torch.float32
    assert torch.all(out.abs() <= math.pi) and torch.isfinite(out).all()
    assert model.sincos(*inputs).shape == (5, dof, 2)


def test_message_passing_layers():
    """mp_layers stacks further phi_e/phi_v pairs after the paper's one layer, whose state_dict
    names stay those of the shipped files."""
    one = build_model(ModelConfig(), 6, 7)
    two = build_model(ModelConfig(mp_layers=2), 6, 7)
    assert not any(k.startswith("message_layers") for k in one.state_dict())
    layer = parameter_count(one.phi_e) + parameter_count(one.phi_v)
    assert parameter_count(two) == parameter_count(one) + layer
    assert parity_check(two, torch.jit.script(two)) <= 1e-5
    # The second layer reads its neighbours' first-layer output: node 0 now sees node 2.
    torch.manual_seed(0)
    inputs = random_inputs(two.eval(), 1, 7, torch.Generator().manual_seed(1))
    moved = [t.clone() for t in inputs]
    moved[0][0, 2] += 1.0
    for model, sees in ((one.eval(), False), (two, True)):
        changed = not torch.allclose(model.sincos(*inputs)[0, 0], model.sincos(*moved)[0, 0])
        assert changed == sees


def test_parity_check_catches_differences():
    a = build_model(ModelConfig(), 6, 4)
    torch.manual_seed(5)
    b = build_model(ModelConfig(), 6, 4)
    with pytest.raises(RuntimeError, match="differ"):
        parity_check(a, torch.jit.script(b))


@pytest.mark.parametrize("kind,encoder", [("simpnet", "tokens"), ("kg-planner", "corners"), ("simpnet", "concat")])
def test_padding_boxes_do_not_change_output(kind, encoder):
    """Masked (padding) box slots, whatever they hold, do not change the output; tokens and KG
    take any number of boxes."""
    torch.manual_seed(0)
    model = build_model(ModelConfig(kind=kind, obstacle_encoder=encoder), 6, 9).eval()
    g = torch.Generator().manual_seed(2)
    features, q, q_target, boxes, _ = random_inputs(model, 4, 3, g)
    mask = torch.ones(4, 3, dtype=torch.bool)
    base = model(features, q, q_target, boxes, mask)
    for extra in (1, 6):
        junk = torch.randn(4, extra, 6, generator=g)
        padded = torch.cat([boxes, junk], dim=1)
        pmask = torch.cat([mask, torch.zeros(4, extra, dtype=torch.bool)], dim=1)
        torch.testing.assert_close(model(features, q, q_target, padded, pmask), base, atol=1e-5, rtol=0)
    if encoder == "concat":
        with pytest.raises(ValueError, match="at most 9"):
            model(features, q, q_target, torch.zeros(4, 10, 6), torch.ones(4, 10, dtype=torch.bool))
    else:
        out = model(features, q, q_target, torch.randn(4, 12, 6, generator=g).abs(), torch.rand(4, 12, generator=g) > 0.5)
        assert out.shape == (4, 6) and torch.isfinite(out).all()
    # No box at all (masked slots, or n_obs = 0 as the planner passes for max_obstacles = 0): finite.
    for n in (0, 2):
        out = model(features, q, q_target, torch.zeros(4, n, 6), torch.zeros(4, n, dtype=torch.bool))
        assert out.shape == (4, 6) and torch.isfinite(out).all()


def test_attention_is_per_sample():
    """A sample's output does not depend on the other samples of its batch."""
    torch.manual_seed(0)
    model = build_model(ModelConfig(obstacle_encoder="tokens"), 6, 4).eval()
    inputs = random_inputs(model, 6, 4, torch.Generator().manual_seed(3))
    full = model(*inputs)
    torch.testing.assert_close(model(*(x[2:3] for x in inputs)), full[2:3], atol=1e-5, rtol=0)


@pytest.mark.parametrize("kind,encoder", KINDS, ids=KIND_IDS)
def test_loss_goes_down(robot, data_root, kind, encoder):
    mc = ModelConfig(kind=kind, obstacle_encoder=encoder)
    data = load_dataset(DataConfig(root=str(data_root)), mc.feature_kind, robot)
    torch.manual_seed(0)
    model = build_model(mc, data.dof, data.max_obstacles)
    model.set_normalisation(data.stats)
    model.train()
    optimiser = torch.optim.Adam(model.parameters(), lr=1e-3)
    batch = data.train.batch(torch.arange(64))
    losses = []
    for _ in range(25):
        loss = torch.nn.functional.mse_loss(model.sincos(*batch[:5]), batch[5])
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        losses.append(loss.item())
    assert np.mean(losses[-5:]) < 0.95 * np.mean(losses[:5])


# --- training and export --------------------------------------------------------------------

@pytest.fixture(scope="module")
def trained(tmp_path_factory, data_root):
    """One short train() + export() per model kind."""
    out = {}
    base = tmp_path_factory.mktemp("trained")
    for kind, encoder in KINDS:
        name = f"{kind}-{encoder}"
        result = train(tiny(data_root, kind, encoder, epochs=1), out_dir=base / name)
        out[name] = (result, export(result.best_checkpoint, base / f"{name}.pt"))
    return out


@pytest.mark.parametrize("name", KIND_IDS)
def test_export_file(trained, robot, name):
    result, path = trained[name]
    kind, encoder = KINDS[KIND_IDS.index(name)]
    # MPNet defaults to SPEC's full-width PNet (about 18 MB); the others stay small.
    assert path.is_file() and path.stat().st_size < (20 if kind == "mpnet" else 8) * 2**20
    meta = read_metadata(path)
    contract = meta["simpnet"]
    assert contract["planner"] == kind and contract["obstacle_encoder"] == encoder
    assert contract["feature_kind"] == simpnet.planners.REGISTRY[kind].feature_kind and contract["dof"] == 6
    assert contract["robot"] == "ur5e"
    assert contract["max_obstacles"] == (7 if encoder == "concat" else 0)
    training = meta["training"]
    assert training["training_data_hash"] == load_checkpoint(result.best_checkpoint)["meta"]["data_hash"]
    assert len(training["training_data_hash"]) == 64 and "git_commit" in training
    assert training["config"]["model"]["kind"] == kind and training["parameters"] == result.parameters
    module = torch.jit.load(str(path))
    assert module.training  # dropout on when sampling
    # The planner's loader accepts it and gets (B, dof) radians.
    sampler = neural.TorchSampler(path)
    assert sampler.metadata.planner == kind
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (8, 6)).astype(np.float32)
    goal = q[::-1].copy()
    features = node_features_batch(robot, q, goal, contract["feature_kind"])
    boxes = np.zeros((8, contract["max_obstacles"] or 4, 6), np.float32)
    boxes[:, :4] = simpnet.workspaces.network_boxes(simpnet.workspaces.generate("simple", 3))
    mask = np.zeros(boxes.shape[:2], bool)
    mask[:, :4] = True
    out = sampler(features, q, goal, boxes, mask, seed=4)
    assert out.shape == (8, 6) and np.isfinite(out).all() and np.all(np.abs(out) <= np.pi)
    np.testing.assert_array_equal(out, sampler(features, q, goal, boxes, mask, seed=4))  # seeded dropout


def test_exported_matches_checkpoint_in_eval(trained):
    from simpnet.learn.export import model_from_checkpoint

    result, path = trained["simpnet-concat"]
    model, _ = model_from_checkpoint(result.best_checkpoint)
    module = torch.jit.load(str(path)).eval()
    inputs = random_inputs(model, 10, 7, torch.Generator().manual_seed(9))
    with torch.no_grad():
        torch.testing.assert_close(module(*inputs), model(*inputs), atol=1e-5, rtol=0)


def test_train_outputs(trained):
    result, _ = trained["simpnet-concat"]
    assert result.checkpoint.is_file() and result.best_checkpoint.is_file()
    lines = (result.out_dir / "metrics.jsonl").read_text().splitlines()
    assert len(lines) == 1 and {"train_loss", "val_loss", "samples_per_s"} <= set(json.loads(lines[0]))
    assert Config.load(result.out_dir / "config.toml").model.kind == "simpnet"
    assert result.n_train > 0 and result.n_val > 0 and result.samples_per_s > 0


def test_seven_dof_end_to_end(tmp_path, seven_urdf):
    arm = simpnet.Robot.from_urdf(seven_urdf)
    root = make_synthetic_dataset(tmp_path / "data", robot=arm, paths_per_workspace=8, workspace_seeds=(0,))
    config = tiny(root, "simpnet", epochs=1).replace(data={"robot": str(seven_urdf)})
    result = train(config, out_dir=tmp_path / "run")
    path = export(result.best_checkpoint, tmp_path / "seven.pt")
    meta = read_metadata(path)["simpnet"]
    assert meta["dof"] == 7 and meta["robot"] == "seven" and meta["max_obstacles"] == 4
    module = torch.jit.load(str(path))
    q = torch.zeros(3, 7)
    features = torch.from_numpy(node_features_batch(arm, q.double().numpy(), q.double().numpy() + 1, "full"))
    out = module(features, q, q + 1, torch.rand(3, 4, 6), torch.ones(3, 4, dtype=torch.bool))
    assert out.shape == (3, 7)


def test_reproducible_and_resume(tmp_path, data_root):
    config = tiny(data_root, "simpnet", epochs=3)
    a = train(config, out_dir=tmp_path / "a")
    b = train(config, out_dir=tmp_path / "b")
    losses = [(h["train_loss"], h["val_loss"]) for h in a.history]
    assert losses == [(h["train_loss"], h["val_loss"]) for h in b.history] and len(losses) == 3
    # Interrupted after one epoch, then resumed: the same curve as the uninterrupted run.
    first = train(config.replace(train={"epochs": 1}), out_dir=tmp_path / "c")
    assert first.epochs_run == 1
    resumed = train(config, out_dir=tmp_path / "c")
    assert resumed.epochs_run == 2
    assert [(h["train_loss"], h["val_loss"]) for h in resumed.history] == losses
    assert len((tmp_path / "c" / "metrics.jsonl").read_text().splitlines()) == 3
    # Finished: a rerun trains nothing, and reports the checkpoint's epochs' throughput.
    rerun = train(config, out_dir=tmp_path / "c")
    assert rerun.epochs_run == 0
    rates = [h["samples_per_s"] for h in rerun.history]
    assert min(rates) <= rerun.samples_per_s <= max(rates) and rerun.samples_per_s > 0
    # Other settings in the same folder: refused.
    with pytest.raises(ValueError, match="other settings"):
        train(config.replace(model={"d_node": 32}), out_dir=tmp_path / "c")


def test_early_stopping(tmp_path, data_root):
    # lr so large the validation loss cannot keep improving: stops after `patience` bad epochs.
    result = train(tiny(data_root, "simpnet", epochs=12, lr=0.5, patience=1, progress=True), out_dir=tmp_path / "run")
    assert result.stopped_early and len(result.history) < 12
    assert result.best_epoch == int(np.argmin([h["val_loss"] for h in result.history]))


def test_min_delta_counts_only_clear_improvements(tmp_path, data_root):
    """With min_delta, patience runs from the last epoch that beat the best by more than it
    (here none after the first), while best.pt still keeps the lowest loss; a run cut and resumed
    stops at the same epoch; a negative threshold is refused by name."""
    options = {"epochs": 12, "patience": 2, "min_delta": 10.0}
    result = train(tiny(data_root, "simpnet", **options), out_dir=tmp_path / "run")
    assert result.stopped_early and len(result.history) == 3
    assert result.best_epoch == int(np.argmin([h["val_loss"] for h in result.history]))
    assert load_checkpoint(tmp_path / "run" / "best.pt")["epoch"] == result.best_epoch
    train(tiny(data_root, "simpnet", **{**options, "epochs": 2}), out_dir=tmp_path / "cut")
    resumed = train(tiny(data_root, "simpnet", **options), out_dir=tmp_path / "cut")
    assert resumed.stopped_early and len(resumed.history) == 3
    with pytest.raises(ValueError, match="train.min_delta"):
        tiny(data_root, "simpnet", min_delta=-0.1)


def test_smoke_without_data(tmp_path):
    result = train(Config.load(ROOT / "configs" / "smoke.toml"), smoke=True, out_dir=tmp_path / "smoke")
    assert result.epochs_run == 2 and (tmp_path / "smoke" / "smoke-data" / "manifest.json").is_file()
    assert all(h["steps"] <= 4 for h in result.history)
    with pytest.raises(ValueError, match="data.root"):
        train(Config(), out_dir=tmp_path / "nodata")


@pytest.mark.slow
def test_ddp_two_processes_gloo(tmp_path, data_root):
    config = tmp_path / "ddp.toml"
    config.write_text(tiny(data_root, "simpnet", epochs=2).to_toml())
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONWARNINGS": "ignore::DeprecationWarning"}
    proc = subprocess.run(
        [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node=2",
         "-m", "simpnet.cli", "train", str(config), "--smoke", "--device", "cpu",
         "--out-dir", str(tmp_path / "run")],
        capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    assert summary["world_size"] == 2 and summary["epochs_run"] == 2
    ckpt = load_checkpoint(tmp_path / "run" / "checkpoint.pt")
    assert ckpt["epoch"] == 1 and len(ckpt["history"]) == 2
    assert len((tmp_path / "run" / "metrics.jsonl").read_text().splitlines()) == 2  # rank 0 only


def test_parameter_counts_and_sizes():
    """Default sizes for the UR5e (complex family: 7 concat slots): MPNet is SPEC's full-width
    PNet (about 4.4 M parameters, 18 MB); the others stay well under 8 MB."""
    for kind, encoder in KINDS:
        model = build_model(ModelConfig(kind=kind, obstacle_encoder=encoder), 6, 7)
        if kind == "mpnet":
            assert 4.2e6 < parameter_count(model) < 4.6e6
            assert not isinstance(model.net[-2], torch.nn.Dropout)  # none after the last hidden layer
            assert isinstance(model.net[-4], torch.nn.Dropout)
        else:
            assert parameter_count(model) * 4 < 6 * 2**20


def _tensorboard_scalars(log_dir):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    events = EventAccumulator(str(log_dir))
    events.Reload()
    return {tag: [(e.step, e.value) for e in events.Scalars(tag)] for tag in events.Tags()["scalars"]}


def test_tensorboard_event_files(tmp_path, data_root):
    """Training writes TensorBoard event files with the metrics.jsonl scalars, epoch by epoch;
    a resumed run continues the curves, and one whose event files were deleted writes them again."""
    import shutil

    out = tmp_path / "run"
    train(tiny(data_root, "simpnet", epochs=2, patience=0), out_dir=out)
    history = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    scalars = _tensorboard_scalars(out / "tensorboard")
    assert {"train_loss", "val_loss", "samples_per_s", "lr"} <= set(scalars)
    for tag in ("train_loss", "val_loss"):
        assert [step for step, _ in scalars[tag]] == [0, 1]
        assert [v for _, v in scalars[tag]] == pytest.approx([h[tag] for h in history], rel=1e-6)

    train(tiny(data_root, "simpnet", epochs=3, patience=0), out_dir=out)  # resumes: one more epoch
    history = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert [s for s, _ in _tensorboard_scalars(out / "tensorboard")["val_loss"]] == [0, 1, 2]

    shutil.rmtree(out / "tensorboard")
    train(tiny(data_root, "simpnet", epochs=4, patience=0), out_dir=out)
    scalars = _tensorboard_scalars(out / "tensorboard")["train_loss"]
    history = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    assert [s for s, _ in scalars] == [0, 1, 2, 3]
    assert [v for _, v in scalars] == pytest.approx([h["train_loss"] for h in history], rel=1e-6)
