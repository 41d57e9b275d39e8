"""Train, export and card the shipped models: the commands their model cards name.

    python scripts/train_models.py simpnet-complex simpnet-simple ...   # names of configs/*.toml
    python scripts/train_models.py --recheck simpnet-complex ...          # only the planning check
    python scripts/train_models.py --check-queries 200 ...                # a larger planning check
    python scripts/train_models.py --max-epochs 90 mpnet-simple           # stop at 90 epochs in all
    python scripts/train_models.py --cards mpnet-simple ...               # only the cards, from their json

For each name: what `simpnet train configs/<name>.toml --export models/<name>.pt` does, then the planning
check of the card (50 queries in unseen workspaces of the model's families, pure neural mode),
then models/<name>.md. With --recheck: only the planning check of the shipped model, with
today's code and default collision backend, rewriting models/<name>.json's "planning" and the
card (training figures kept). With --max-epochs N: training ends after N epochs in all (a resumed
checkpoint's included) even where the config's cap and patience would go on, for a run that must
fit a time budget; the card names the flag and says the run was cut there, and the same command
with a larger N (or none) resumes it. Threads per run: SIMPNET_TRAIN_THREADS, else the config's
train.threads, else 1 (so two runs can share a 2-core machine); the card records the number used.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CARD_QUERIES = 50
CARD_WORKSPACES = (1000, 1001)


def planning_check(model: Path, planner: str, families: list[str], commit: str | None = None,
                   queries: int = CARD_QUERIES) -> dict:
    """The card's planning check (``queries`` in all); ``commit``: the code it ran on (read
    before this command rewrote any tracked file; default: now). The paper's sampler
    (``encoder_dropout=True``) and SPEC's 5 replanning rounds, as every card's check before
    simpnet.plan's defaults changed, so the cards stay comparable; simpnet.plan's other defaults
    (proposals, corner cutting)."""
    import numpy as np

    import simpnet
    from simpnet import workspaces
    from simpnet.neural import SPEC_REPLAN_ATTEMPTS

    robot = simpnet.Robot.ur5e()
    rows = []
    per = queries // (len(families) * len(CARD_WORKSPACES))
    for family in families:
        for seed in CARD_WORKSPACES:
            scene = workspaces.generate(family, seed)
            checker = simpnet.CollisionChecker(robot, scene)  # the default backend
            pairs = workspaces.sample_queries(robot, scene, per, seed=seed, checker=checker)
            hard = workspaces.hard_mask(checker, pairs)
            seen = workspaces.network_boxes(scene)  # the paper's view: furniture hidden
            for i, (start, goal) in enumerate(pairs):
                r = simpnet.plan(start, goal, checker, planner=planner, model=str(model),
                                 time_limit=5.0, seed=i, obstacles=seen, encoder_dropout=True,
                                 replan_attempts=SPEC_REPLAN_ATTEMPTS)
                rows.append({"family": family, "hard": bool(hard[i]), "success": r.success,
                             "fine": bool(r.success and checker.check_path(r.path, 0.01)),
                             "time": r.planning_time, "cost": r.cost if r.success else None})
    ok = [r for r in rows if r["success"]]
    hard = [r for r in rows if r["hard"]]
    from simpnet._provenance import git_commit

    return {"queries": len(rows), "workspace_seeds": list(CARD_WORKSPACES), "families": families,
            "encoder_dropout": True,
            "checker": checker.backend, "commit": commit or git_commit(short=True),
            "success": float(np.mean([r["success"] for r in rows])),
            "success_fine_0.01": float(np.mean([r["fine"] for r in rows])),
            "hard_queries": len(hard),
            "hard_success": float(np.mean([r["success"] for r in hard])) if hard else None,
            "mean_time": float(np.mean([r["time"] for r in rows])),
            "median_time": float(np.median([r["time"] for r in rows])),
            "mean_cost": float(np.mean([r["cost"] for r in ok])) if ok else None}


#: The issue's bound on a learned baseline's best validation loss, as a multiple of SIMPNet's.
BASELINE_BOUND = 3.0


def stopped_at_limit(t: dict) -> bool:
    """Whether the run ended at its epoch limit with its best loss at the last epoch: still improving."""
    return not t.get("stopped_early", True) and t["best_epoch"] + 1 == t["epochs"]


def epoch_limit(t: dict) -> str:
    """The limit that ended the run: --max-epochs when the command cut it there, else the config's cap."""
    return f"`--max-epochs {t['max_epochs']}`" if t.get("max_epochs") else "the config's epoch cap"


def stopping_rule(t: dict) -> str:
    """The card's words for the early-stopping rule (cards before the rule was recorded: "from the config")."""
    if "patience" not in t:
        return "early stopping patience from the config"
    rule = (f"early stopping after {t['patience']} epochs without a validation loss "
            + (f"more than {t['min_delta']:g} below the best" if t.get("min_delta") else "below the best"))
    return rule + (": it stopped by that rule" if t.get("stopped_early") else "")


def curve_lines(t: dict) -> list[str]:
    """The validation curve as a table row: every epoch up to 15, else every fifth and the last."""
    curve = [v for v in t.get("val_curve", []) if v is not None]
    if not curve:
        return []
    shown = range(len(curve)) if len(curve) <= 15 else sorted({*range(0, len(curve), 5), len(curve) - 1})
    return ["", "| epoch | " + " | ".join(str(e + 1) for e in shown) + " |",
            "|---|" + "---|" * len(shown), "| val MSE | " + " | ".join(f"{curve[e]:.4f}" for e in shown) + " |", ""]


def against_simpnet(name: str, m: dict, t: dict) -> list[str]:
    """A baseline card's comparison with SIMPNet's best validation loss on the same data (the
    shipped models/simpnet-<family>.json), or nothing for SIMPNet itself or without that card."""
    if m["planner"] not in ("mpnet", "kg-planner") or len(t["families"]) != 1:
        return []
    reference = ROOT / "models" / f"simpnet-{t['families'][0]}.json"
    if not reference.is_file():
        return []
    theirs = json.loads(reference.read_text())["train"]
    if theirs.get("data_hash") != t["data_hash"]:
        return []
    ratio = t["best_val_loss"] / theirs["best_val_loss"]
    return ["", "## Against SIMPNet",
            f"Best validation loss {t['best_val_loss']:.5f} = {ratio:.1f}x SIMPNet's {theirs['best_val_loss']:.5f} "
            f"on the same data (`models/simpnet-{t['families'][0]}.pt`); the bound a fair baseline should meet is "
            f"{BASELINE_BOUND:.0f}x: {'met' if ratio <= BASELINE_BOUND else 'not met'}."
            + (f" It was still improving when it stopped at {epoch_limit(t)} ("
               f"the curve: `runs/{name}/metrics.jsonl`), so more epochs would lower the ratio."
               if stopped_at_limit(t) and ratio > BASELINE_BOUND else "")] + (
        MPNET_WHY if m["planner"] == "mpnet" and ratio > BASELINE_BOUND and not stopped_at_limit(t) else [])


#: Why an MPNet trained until early stopping stays above the bound (docs/baselines.md).
MPNET_WHY = [
    "", "## Why its validation loss is high",
    "It was trained until early stopping, so more epochs would not close the gap. The original PNet "
    "(SPEC section 4) keeps Dropout 0.5 after nine of its ten hidden layers. `docs/baselines.md` "
    "(\"At a higher rate, SPEC's architecture\") shows by a one-batch overfit check (`python "
    "scripts/overfit_check.py --steps 1000 --lr 1e-3 --only mpnet`) that the architecture can fit "
    "(eval loss 0.0070 without dropout, 0.0095 with dropout 0.1) but with SPEC's dropout 0.5 stays at "
    "0.204 against SIMPNet's 0.0037: the dropout holds it near the mean. SPEC's architecture is kept as "
    "the baseline, as the paper compares against it."]


def run_dir(name: str, info: dict) -> str:
    """The training run of the shipped file: the last DAgger round's (its model's folder), else
    ``runs/<name>``."""
    rounds = info.get("dagger", {}).get("rounds", [])
    if len(rounds) > 1:
        return str(Path(rounds[-1]["model"]).parent)
    return f"runs/{name}"


def card(name: str, info: dict) -> str:
    m, t, p = info["meta"], info["train"], info["planning"]
    check_flag = f" --check-queries {p['queries']}" if p["queries"] != CARD_QUERIES else ""
    lines = [
        f"# {name}", "",
        f"A `{m['planner']}` sampler ({m['feature_kind']} node features, `{m['obstacle_encoder']}` "
        f"obstacle encoder, {m['max_obstacles']} box slots) for the {m['robot']} ({m['dof']} joints).", "",
        "## Data",
        f"- Oracle data set `{t['data_root']}`"
        + (f" and the DAgger rounds' failures `{'`, `'.join(t['extra_roots'])}`" if t.get("extra_roots") else "")
        + f" (data hash `{t['data_hash']}`), families: "
        f"{', '.join(t['families'])}; {t['n_train']} training / {t['n_val']} validation samples "
        "(waypoint t, last waypoint, boxes) -> waypoint t+1, paths and reversed paths, split by path.",
        (f"- Collected with `{t['collect_command']}` (the settings in the data set manifest)"
         if t.get("collect_command") else  # cards written before the command was recorded
         "- Collected with `simpnet collect --out data/oracle` (the default settings: RRT* oracle, "
         "see the data set manifest)")
        + ("; the rounds with `simpnet collect --learner` (docs/data.md)." if t.get("extra_roots") else "."), "",
        "## Command",
        f"```\npython scripts/train_models.py {name}"
        + (f" --max-epochs {t['max_epochs']}" if t.get("max_epochs") else "")
        + f"\n# = simpnet train configs/{name}.toml --export models/{name}.pt, then this card"
        + (f" (training cut at {t['max_epochs']} epochs in all)" if t.get("max_epochs") else "") + "\n"
        + (f"python scripts/dagger.py {name} {info['dagger']['args']}\n# the DAgger rounds from that model; "
           "the last round's model is this file\n" if "dagger" in info else "") + "```", "",
        "## Training",
        f"- Epochs run: {t['epochs']} (best epoch {t['best_epoch'] + 1}, " + stopping_rule(t)
        + (f"; cut at `--max-epochs {t['max_epochs']}` to fit this machine's time, before the config's cap or "
           "patience ended it: the same command with a larger limit resumes the checkpoint" if t.get("max_epochs")
           else "") + "), "
        f"wall time {t['wall_time_s']:.0f} s on this machine's CPU ("
        + (f"{t['threads']} thread(s)" if len({r.get("threads", t["threads"]) for r in t.get("runs", [])}) <= 1
           else "threads per run as listed") + "), "
        f"{t['samples_per_s']:.0f} samples/s"
        + (" (in " + " + ".join(f"{r['epochs']} epochs / {r['wall_time_s']:.0f} s"
                                + (f" on {r['threads']} thread(s)" if "threads" in r else "") for r in t["runs"])
           + ": the later run resumed the first one's checkpoint, which gives the same weights as one run)"
           if len(t.get("runs", [])) > 1 else "") + ".",
        f"- Training curves: TensorBoard event files in `{run_dir(name, info)}/tensorboard` "
        f"(`tensorboard --logdir runs`), the same scalars in `{run_dir(name, info)}/metrics.jsonl`.",
        *curve_lines(t),
        f"- Best validation loss (MSE on sin/cos): {t['best_val_loss']:.5f}"
        + (f" at the last epoch: it stopped at {epoch_limit(t)}, still improving, not by early stopping."
           if stopped_at_limit(t) else "."),
        f"- Parameters: {t['parameters']}; file size {info['file_bytes'] / 1e6:.2f} MB; git commit {t['commit']}.",
        "- No GPU was lent to this task: trained on CPU, sized to fit (see the config for epochs).", "",
        *([] if "dagger" not in info else [
            "## DAgger rounds",
            "Each round's model planned fresh seeded queries in the training workspaces (pure neural, "
            "paper mode); the oracle's paths of its failures were added and the model retrained from "
            "scratch. Unseen solved: the planning check's rule (below) with " + str(info["dagger"]["check_queries"])
            + " queries.", "",
            "| round | paths added | training-workspace queries solved | unseen solved | best val loss |",
            "|---|---|---|---|---|",
            *[f"| {r['round']} | {r.get('paths_added', 0)} | {100 * r['next_queries']['learner_success']:.1f} % "
              f"of {r['next_queries']['queries']} | {100 * r['planning']['success']:.1f} % | "
              + (f"{r['best_val_loss']:.5f}" if r.get("best_val_loss") is not None else "") + " |"
              for r in info["dagger"]["rounds"]], ""]),
        "## Planning check",
        f"{p['queries']} queries in unseen workspaces (seeds {', '.join(map(str, p['workspace_seeds']))}) "
        f"of the {', '.join(p['families'])} family, pure neural mode (no fallback"
        + (", the paper's sampler: dropout in the obstacle encoder too" if p.get("encoder_dropout") else "")
        + "), time limit 5 s, "
        f"resolution 0.05, collision backend {p.get('checker', 'fcl')}"
        + (f", commit {p['commit']}" if p.get("commit") else "") + ":",
        f"- Success {100 * p['success']:.0f} % ({100 * p['success_fine_0.01']:.0f} % also valid at 0.01 rad); "
        f"hard subset ({p['hard_queries']} queries): "
        + (f"{100 * p['hard_success']:.0f} %" if p["hard_success"] is not None else "n/a") + ".",
        f"- Planning time mean {p['mean_time'] * 1e3:.0f} ms, median {p['median_time'] * 1e3:.0f} ms; "
        + (f"mean cost {p['mean_cost']:.2f} (unwrapped joint-space L2)." if p["mean_cost"] is not None
           else "no successes."),
        *against_simpnet(name, m, t),
        *([] if m["planner"] != "kg-planner" else [
            "", "## Why its validation loss is high",
            "It is far above SIMPNet's on the same data. `docs/baselines.md` shows why, by a one-batch "
            "overfit check and a joint-swap test (`python scripts/overfit_check.py`): "
            "its output hardly depends on which joint holds which angle (joint-swap sensitivity below 0.01 "
            "for the shipped KG-Planner models, against 0.39 for SIMPNet's): goal and obstacle nodes joined to every joint, ten GCN "
            "layers and mean pooling smooth the joints together, so it cannot predict per-joint steps."]),
        "", f"Measured by `python scripts/train_models.py{' --recheck' if p.get('rechecked') else ''}"
        f"{check_flag} {name}` "
        f"on this machine; raw figures in `models/{name}.json`.", ""]
    return "\n".join(lines)


def recheck(names: list[str], queries: int = CARD_QUERIES) -> int:
    """The planning check of each shipped model again; its json and card rewritten."""
    import tomllib

    from simpnet._provenance import git_commit

    commit = git_commit(short=True)  # before the first card is rewritten
    for name in names:
        card_json = ROOT / "models" / f"{name}.json"
        info = json.loads(card_json.read_text())
        config = tomllib.loads((ROOT / "configs" / f"{name}.toml").read_text())
        print(f"+ planning check of models/{name}.pt", flush=True)
        info["planning"] = planning_check(ROOT / "models" / f"{name}.pt", info["meta"]["planner"],
                                          config["data"]["families"], commit, queries)
        info["planning"]["rechecked"] = True
        card_json.write_text(json.dumps(info, indent=1, default=str) + "\n")
        (ROOT / "models" / f"{name}.md").write_text(card(name, info))
        print(json.dumps(info["planning"]), flush=True)
    return 0


def main(names: list[str], queries: int = CARD_QUERIES, max_epochs: int | None = None,
         threads_override: int | None = None) -> int:
    import tomllib

    import torch

    from simpnet.learn import export, train
    from simpnet.learn.config import TrainConfig

    from simpnet._provenance import git_commit

    commit = git_commit(short=True)  # before this command writes a shipped (tracked) model file
    for name in names:
        config_path = ROOT / "configs" / f"{name}.toml"
        config = tomllib.loads(config_path.read_text())
        out = ROOT / "models" / f"{name}.pt"
        print(f"+ simpnet train configs/{name}.toml --export models/{name}.pt", flush=True)
        card_json = ROOT / "models" / f"{name}.json"
        earlier = json.loads(card_json.read_text())["train"] if card_json.is_file() else {}
        start = time.perf_counter()
        cut = max_epochs is not None and max_epochs < config["train"].get("epochs", TrainConfig.epochs)
        if cut:
            config = {**config, "train": {**config["train"], "epochs": max_epochs}}
        # The threads the run uses (and its card records): SIMPNET_TRAIN_THREADS over the config's.
        threads = threads_override or config["train"].get("threads") or 1
        config = {**config, "train": {**config["train"], "threads": threads}}
        torch.set_num_threads(threads)
        result = train(config)
        export(result.best_checkpoint, out, overwrite=True)  # the shipped file it replaces is in git
        wall = time.perf_counter() - start
        runs = card_runs(earlier, result.history, result.epochs_run, wall)
        if result.epochs_run:  # this run is the last one listed
            runs[-1]["threads"] = threads
        info = train_info(config["data"], result, out, runs)
        if cut and not result.stopped_early:
            info["train"]["max_epochs"] = max_epochs
        write_card(name, info, queries=queries, commit=commit)
    return 0


def card_runs(earlier: dict, history: list[dict], epochs_run: int, wall: float) -> list[dict]:
    """The training runs a card lists: this one (``epochs_run`` epochs in ``wall`` s) and, when
    it resumed a checkpoint (``history`` longer than ``epochs_run``), the earlier ones: the
    previous card's (``earlier``: its "train" block) where they account for the resumed epochs,
    else one run of those epochs timed from the checkpoint's history. A run that trained no epoch
    (a rerun that only exported and checked) is not listed."""
    runs = [{"epochs": epochs_run, "wall_time_s": wall}]
    resumed = len(history) - epochs_run
    if not resumed:
        return runs
    before = earlier.get("runs") or [{"epochs": earlier.get("epochs"), "wall_time_s": earlier.get("wall_time_s")}]
    if sum(r["epochs"] or 0 for r in before) != resumed or any(r["wall_time_s"] is None for r in before):
        # The card is another run's (or none was written): the resumed epochs' own times, from
        # the checkpoint's history (training epochs only, without loading the data).
        before = [{"epochs": resumed, "wall_time_s": sum(h["epoch_time_s"] for h in history[:resumed]),
                   "from": "checkpoint history"}]
    return [r for r in before + runs if r["epochs"]]


def train_info(data: dict, result, out: Path, runs: list[dict]) -> dict:
    """A card's record of a training run exported to ``out`` (``data``: the config's [data]); its
    threads: the config's train.threads, else torch's (what train() left in place)."""
    import torch

    from simpnet.learn import read_metadata

    threads = result.config.train.threads or torch.get_num_threads()

    meta = read_metadata(out)
    extra = list(data.get("extra_roots", []))
    digest = meta["training"]["training_data_hash"]  # what the checkpoint was trained on
    info = {"meta": meta["simpnet"],
            "train": {"data_root": data["root"], "families": data["families"], "data_hash": digest[:16],
                      "n_train": result.n_train, "n_val": result.n_val,
                      "epochs": len(result.history), "best_epoch": result.best_epoch,
                      "best_val_loss": result.best_val_loss, "stopped_early": result.stopped_early,
                      "patience": result.config.train.patience, "min_delta": result.config.train.min_delta,
                      "val_curve": [h["val_loss"] for h in result.history],
                      "wall_time_s": sum(r["wall_time_s"] for r in runs), "runs": runs, "threads": threads,
                      "samples_per_s": result.samples_per_s,
                      "parameters": result.parameters, "commit": meta["training"].get("git_commit")},
            "file_bytes": out.stat().st_size}
    if extra:
        info["train"]["extra_roots"] = extra
    info["train"]["collect_command"] = collect_command(data["root"])
    return info


def collect_command(root: str) -> str:
    """The command that collects the data set at ``root`` (relative to the repository), from its
    manifest's settings."""
    from simpnet.data import CollectConfig, load_manifest

    return CollectConfig.from_dict(load_manifest(ROOT / root)["config"]).command(root)


def write_card(name: str, info: dict, models: Path = ROOT / "models", queries: int = CARD_QUERIES,
               commit: str | None = None) -> None:
    """The card's planning check of models/<name>.pt, then models/<name>.json and .md; ``commit``:
    the code the check runs on, read before the new model files were written (default: now)."""
    info["planning"] = planning_check(models / f"{name}.pt", info["meta"]["planner"], info["train"]["families"],
                                      commit=commit, queries=queries)
    (models / f"{name}.json").write_text(json.dumps(info, indent=1, default=str) + "\n")
    (models / f"{name}.md").write_text(card(name, info))
    print(json.dumps(info["planning"]), flush=True)


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("names", nargs="+", help="names of configs/*.toml")
    parser.add_argument("--recheck", action="store_true", help="only the planning check of the shipped model")
    parser.add_argument("--cards", action="store_true",
                        help="only rewrite each models/<name>.md from its models/<name>.json (no training, no check)")
    parser.add_argument("--check-queries", type=int, default=CARD_QUERIES,
                        help=f"queries of the card's planning check (default {CARD_QUERIES}; a multiple of 2)")
    parser.add_argument("--max-epochs", type=int, default=None,
                        help="end training after this many epochs in all (a resumed checkpoint's included), "
                             "below the config's cap; the card says the run was cut there")
    args = parser.parse_args()
    if args.check_queries < 2 or args.check_queries % 2:
        parser.error(f"--check-queries: expected an even number >= 2, got {args.check_queries}")
    if args.max_epochs is not None and args.max_epochs < 1:
        parser.error(f"--max-epochs: expected >= 1, got {args.max_epochs}")
    if args.max_epochs is not None and args.recheck:
        parser.error("--max-epochs: not with --recheck (which trains nothing)")
    threads_env = os.environ.get("SIMPNET_TRAIN_THREADS", "")
    if threads_env and not (threads_env.isdigit() and int(threads_env) >= 1):
        parser.error(f"SIMPNET_TRAIN_THREADS: expected a number of threads >= 1, got {threads_env!r}")
    if args.cards:
        for card_name in args.names:
            info = json.loads((ROOT / "models" / f"{card_name}.json").read_text())
            (ROOT / "models" / f"{card_name}.md").write_text(card(card_name, info))
        sys.exit(0)
    sys.exit(recheck(args.names, args.check_queries) if args.recheck
             else main(args.names, args.check_queries, args.max_epochs, int(threads_env) if threads_env else None))
