"""scripts/train_models.py's model cards: a run cut by --max-epochs says so, names the flag in
its command and in the comparison with SIMPNet; the flag's bad values are errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _baseline_info(max_epochs: int | None) -> dict:
    info = json.loads((ROOT / "models" / "mpnet-simple.json").read_text())
    simpnet = json.loads((ROOT / "models" / "simpnet-simple.json").read_text())["train"]
    t = info["train"]
    # A run still improving at its last epoch, on SIMPNet-simple's data, 4x its loss.
    t.update(data_hash=simpnet["data_hash"], epochs=40, best_epoch=39, stopped_early=False,
             best_val_loss=4 * simpnet["best_val_loss"])
    t.pop("max_epochs", None)
    if max_epochs is not None:
        t["max_epochs"] = max_epochs
    return info


def test_a_card_of_a_run_cut_by_max_epochs_names_the_flag_and_says_it_was_still_improving(repo_module):
    tm = repo_module("scripts/train_models.py")
    cut = tm.card("mpnet-simple", _baseline_info(40))
    assert "python scripts/train_models.py mpnet-simple --max-epochs 40\n" in cut
    assert "cut at `--max-epochs 40`" in cut
    assert "it stopped at `--max-epochs 40`, still improving, not by early stopping" in cut
    assert "4.0x SIMPNet's" in cut and "not met" in cut
    assert "still improving when it stopped at `--max-epochs 40`" in cut
    plain = tm.card("mpnet-simple", _baseline_info(None))
    assert "--max-epochs" not in plain
    assert "it stopped at the config's epoch cap, still improving" in plain
    # Still improving: more epochs would help, so no reason is claimed.
    assert "## Why its validation loss is high" not in cut + plain


def test_an_mpnet_card_over_the_bound_after_early_stopping_says_why(repo_module):
    tm = repo_module("scripts/train_models.py")
    info = _baseline_info(None)
    info["train"].update(stopped_early=True, best_epoch=34)
    text = tm.card("mpnet-simple", info)
    assert "4.0x SIMPNet's" in text and "not met" in text
    assert "## Why its validation loss is high" in text and "trained until early stopping" in text
    assert "scripts/overfit_check.py" in text and "docs/baselines.md" in text
    # Within the bound: nothing to explain.
    info["train"]["best_val_loss"] = 2 * json.loads((ROOT / "models" / "simpnet-simple.json").read_text())["train"][
        "best_val_loss"]
    within = tm.card("mpnet-simple", info)
    assert "2.0x SIMPNet's" in within and ": met." in within and "## Why" not in within


def test_a_card_names_its_stopping_rule_and_shows_the_validation_curve(repo_module):
    """Runs recorded with their rule (patience, min_delta) say it and whether it ended them; the
    curve is in the card (every fifth epoch and the last past 15)."""
    tm = repo_module("scripts/train_models.py")
    info = _baseline_info(None)
    curve = [0.5 - 0.01 * e for e in range(17)]
    info["train"].update(stopped_early=True, best_epoch=11, epochs=17, patience=5, min_delta=0.001, val_curve=curve)
    text = tm.card("mpnet-simple", info)
    assert ("early stopping after 5 epochs without a validation loss more than 0.001 below the best: "
            "it stopped by that rule") in text
    assert "| epoch | 1 | 6 | 11 | 16 | 17 |" in text and "| val MSE | 0.5000 | 0.4500 |" in text
    info["train"].update(min_delta=0.0, stopped_early=False, best_epoch=2, val_curve=curve[:3], epochs=3)
    text = tm.card("mpnet-simple", info)
    assert "early stopping after 5 epochs without a validation loss below the best)" in text
    assert "| epoch | 1 | 2 | 3 |" in text
    # A run resumed on other threads lists each run's.
    info["train"].update(runs=[{"epochs": 2, "wall_time_s": 200.0, "threads": 1},
                               {"epochs": 1, "wall_time_s": 60.0, "threads": 2}], threads=2)
    text = tm.card("mpnet-simple", info)
    assert "(threads per run as listed)" in text and "2 epochs / 200 s on 1 thread(s) + 1 epochs / 60 s on 2" in text


def test_max_epochs_must_be_positive_and_not_with_recheck():
    for args, message in ((["--max-epochs", "0", "mpnet-simple"], "--max-epochs: expected >= 1, got 0"),
                          (["--recheck", "--max-epochs", "5", "mpnet-simple"], "--max-epochs: not with --recheck")):
        run = subprocess.run([sys.executable, str(ROOT / "scripts" / "train_models.py"), *args],
                             capture_output=True, text=True, timeout=120)
        assert run.returncode == 2 and message in run.stderr
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "train_models.py"), "mpnet-simple"],
                         capture_output=True, text=True, timeout=120,
                         env={**os.environ, "SIMPNET_TRAIN_THREADS": "two"})
    assert run.returncode == 2 and "SIMPNET_TRAIN_THREADS: expected a number of threads >= 1, got 'two'" in run.stderr


def test_every_shipped_card_is_what_card_writes_from_its_json(repo_module):
    """A card edited by hand, or left behind when card() changed, drifts from its figures."""
    tm = repo_module("scripts/train_models.py")
    cards = sorted((ROOT / "models").glob("*.json"))
    assert len(cards) >= 10
    for path in cards:
        name = path.stem
        assert (ROOT / "models" / f"{name}.md").read_text() == tm.card(name, json.loads(path.read_text())), name


def test_a_card_after_dagger_rounds_points_at_the_last_rounds_training_curves(repo_module):
    """The shipped file is the last round's model: its curves are in that round's run folder."""
    tm = repo_module("scripts/train_models.py")
    info = json.loads((ROOT / "models" / "simpnet-complex.json").read_text())
    assert len(info["dagger"]["rounds"]) == 2
    text = tm.card("simpnet-complex", info)
    assert "TensorBoard event files in `runs/simpnet-complex-dagger-r1/tensorboard`" in text
    assert "`runs/simpnet-complex-dagger-r1/metrics.jsonl`" in text
    info.pop("dagger")
    assert "TensorBoard event files in `runs/simpnet-complex/tensorboard`" in tm.card("simpnet-complex", info)


def test_card_runs_list_the_resumed_runs_and_not_a_rerun_that_trained_nothing(repo_module):
    tm = repo_module("scripts/train_models.py")
    history = [{"epoch_time_s": 10.0}] * 5
    fresh = tm.card_runs({}, history, 5, 60.0)
    assert fresh == [{"epochs": 5, "wall_time_s": 60.0}]
    # Resumed 3 epochs that the previous card accounts for: its runs, then this one.
    earlier = {"runs": [{"epochs": 3, "wall_time_s": 40.0}]}
    assert tm.card_runs(earlier, history, 2, 25.0) == [{"epochs": 3, "wall_time_s": 40.0},
                                                       {"epochs": 2, "wall_time_s": 25.0}]
    # The previous card is another run's: the resumed epochs timed from the checkpoint's history.
    other = {"runs": [{"epochs": 7, "wall_time_s": 90.0}]}
    assert tm.card_runs(other, history, 2, 25.0) == [{"epochs": 3, "wall_time_s": 30.0, "from": "checkpoint history"},
                                                     {"epochs": 2, "wall_time_s": 25.0}]
    # A rerun of a finished checkpoint trains 0 epochs: the card keeps the earlier runs alone.
    done = {"runs": [{"epochs": 5, "wall_time_s": 70.0}]}
    assert tm.card_runs(done, history, 0, 3.0) == [{"epochs": 5, "wall_time_s": 70.0}]


def test_a_card_names_the_command_that_collected_its_data(repo_module, tmp_path):
    # The command comes from the data set's manifest, so a card of a larger or one-family data
    # set does not claim the default collection.
    from simpnet.data import CollectConfig, OracleConfig, collect

    tm = repo_module("scripts/train_models.py")
    config = CollectConfig(families=("complex",), workspace_seeds=(0,), paths_per_workspace=2, shard_size=2,
                           oracle=OracleConfig(min_iterations=50, max_iterations=3000))
    collect(config, tmp_path / "big", backend="serial", progress=False)
    command = tm.collect_command(str(tmp_path / "big"))
    assert command == config.command(tmp_path / "big")
    assert "--family complex --workspaces 1 --paths 2 --shard-size 2 --min-iterations 50" in command
    info = _baseline_info(None)
    info["train"]["collect_command"] = command
    assert f"- Collected with `{command}` (the settings in the data set manifest)" in tm.card("mpnet-simple", info)
    info["train"].pop("collect_command")
    assert "- Collected with `simpnet collect --out data/oracle` (the default settings" in tm.card("mpnet-simple", info)


def test_the_cards_planning_check_uses_the_papers_sampler(monkeypatch, repo_module):
    """Every card's check plans with dropout in the obstacle encoder (encoder_dropout=True), as the
    cards written before simpnet.plan's default changed did, so cards stay comparable."""
    import simpnet
    from simpnet import _core

    script = repo_module("scripts/train_models.py")
    seen = []
    monkeypatch.setattr(simpnet, "plan", lambda *a, **k: seen.append(k) or _core.PlanResult())
    check = script.planning_check(Path("models/simpnet-complex.pt"), "simpnet", ["complex"], commit="x", queries=4)
    assert check["queries"] == 4 and check["encoder_dropout"] is True
    assert seen and all(k["encoder_dropout"] is True for k in seen)
    assert all(k["replan_attempts"] == 5 for k in seen)  # SPEC's rounds, not the library's 11
