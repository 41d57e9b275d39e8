"""DAgger rounds for a model (MPNet's active continual learning, issue 16):

    python scripts/dagger.py simpnet-complex --rounds 2 --queries 300 [--workers 2] [--base M]
        [--config C] [--work DIR]   (C default configs/<name>.toml; DIR default the repository)

Round r (1..R): the model of round r - 1 (round 0: ``--base``, default models/<name>.pt) plans
``--queries`` fresh seeded queries in each seen workspace of its families (pure neural, paper
mode); the oracle collects a path for each query it failed (``simpnet collect --learner``, into
DIR/data/dagger/<name>/round-<r>); then the config is trained again from scratch with every
round's failures added (``data.extra_roots``) into DIR/runs/<name>-dagger-r<r>, and exported
there as model.pt. A last collection measures the final model the same way (its failures are
round R + 1's data). Each round's figures (the learner's success on the training workspaces'
fresh queries, paths added, best validation loss, the card's planning check on unseen
workspaces) go to DIR/runs/<name>-dagger/dagger.json. Everything is seeded: the same command gives
the same data and figures, and an interrupted run resumes (collections and trainings resume).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))


def _rel(path: Path, work: Path) -> str:
    path = Path(path).resolve()
    return str(path.relative_to(work)) if path.is_relative_to(work) else str(path)


def _collect(name: str, round_: int, learner: Path, families: list[str], queries: int, base_root: Path,
             workers: int | None, work: Path) -> dict:
    from simpnet.data import shards as shard_io
    from simpnet.data.collect import CollectConfig, OracleConfig, collect
    from simpnet.data.dagger import LearnerConfig

    base = shard_io.load_manifest(base_root)["config"]  # the base data set's oracle and seeds
    config = CollectConfig(families=tuple(families), workspace_seeds=tuple(base["workspace_seeds"]),
                           paths_per_workspace=queries, shard_size=min(50, queries), seed=round_,
                           oracle=OracleConfig(**base["oracle"]), learner=LearnerConfig(str(learner)))
    out = work / "data" / "dagger" / name / f"round-{round_}"
    print(f"+ simpnet collect --learner {learner} --out {out} --paths {queries} --seed {round_}", flush=True)
    manifest = collect(config, out, workers=workers)
    return {"data": _rel(out, work), "data_path": str(out), "learner": _rel(learner, work),
            "queries": manifest["learner_queries"], "learner_failures": manifest["learner_failures"],
            "learner_success": manifest["learner_success"], "paths_added": manifest["paths"]}


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("name", help="a config of configs/ (without .toml)")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--queries", type=int, default=300, help="queries per seen workspace and round")
    parser.add_argument("--base", type=Path, default=None, help="round 0's model (default models/<name>.pt)")
    parser.add_argument("--workers", type=int, default=None, help="collection workers (default: all cores)")
    parser.add_argument("--check-queries", type=int, default=200, help="planning check queries (unseen)")
    parser.add_argument("--config", type=Path, default=None, help="training config (default configs/<name>.toml)")
    parser.add_argument("--work", type=Path, default=ROOT, help="folder for data/dagger and runs")
    parser.add_argument("--ship", action="store_true",
                        help="export the last round's model to MODELS/<name>.pt with its card")
    parser.add_argument("--models", type=Path, default=ROOT / "models", help="where --ship writes (MODELS)")
    args = parser.parse_args(argv)
    from simpnet._provenance import git_commit

    commit = git_commit(short=True)  # before --ship writes the shipped (tracked) model files
    if args.rounds < 1 or args.queries < 1:
        parser.error("--rounds and --queries: expected >= 1")

    import torch

    import train_models
    from simpnet.learn import Config, export, train

    torch.set_num_threads(1)
    work = args.work.resolve()
    config = Config.load(args.config or ROOT / "configs" / f"{args.name}.toml")
    families = list(config.data.families) or ["simple", "complex"]
    model = (args.base or ROOT / "models" / f"{args.name}.pt").resolve()
    summary_dir = work / "runs" / f"{args.name}-dagger"
    summary_dir.mkdir(parents=True, exist_ok=True)
    rounds, extra = [], []
    check = train_models.planning_check(model, config.model.kind, families, queries=args.check_queries)
    rounds.append({"round": 0, "model": _rel(model, work), "planning": check, "paths_added": 0})
    card_json = model.with_suffix(".json")  # the base model's card figures, when it has one
    if card_json.is_file():
        base_train = json.loads(card_json.read_text())["train"]
        rounds[0].update(best_val_loss=base_train["best_val_loss"], n_train=base_train["n_train"])
    for r in range(1, args.rounds + 2):
        collected = _collect(args.name, r, model, families, args.queries, Path(config.data.root),
                             args.workers, work)
        data_path = collected.pop("data_path")
        rounds[-1]["next_queries"] = collected  # how the model of this round does on fresh queries
        if r == args.rounds + 1:
            break
        extra.append(data_path)
        out_dir = work / "runs" / f"{args.name}-dagger-r{r}"
        round_config = config.replace(data={"extra_roots": list(extra)}, out_dir=str(out_dir))
        print(f"+ train {args.name} with {len(extra)} DAgger round(s) into {out_dir}", flush=True)
        start = time.perf_counter()
        result = train(round_config)
        wall = time.perf_counter() - start
        model = out_dir / "model.pt"
        # A resumed round whose best checkpoint is older than its export keeps that file: the next
        # round's data set is keyed by its bytes (an export now would name another commit).
        if not (model.is_file() and model.stat().st_mtime_ns >= result.best_checkpoint.stat().st_mtime_ns):
            model = export(result.best_checkpoint, model, overwrite=True)
        rounds.append({"round": r, "model": _rel(model, work), "extra_roots": [_rel(e, work) for e in extra],
                       "paths_added": collected["paths_added"],
                       "n_train": result.n_train, "best_val_loss": result.best_val_loss,
                       "epochs": len(result.history), "train_wall_s": wall,
                       "planning": train_models.planning_check(model, config.model.kind, families,
                                                               queries=args.check_queries)})
        (summary_dir / "dagger.json").write_text(json.dumps(rounds, indent=1) + "\n")
    (summary_dir / "dagger.json").write_text(json.dumps(rounds, indent=1) + "\n")
    if args.ship:
        shipped = export(result.best_checkpoint, args.models / f"{args.name}.pt", overwrite=True)
        data = {"root": config.data.root, "families": families, "extra_roots": rounds[-1]["extra_roots"]}
        # A resumed last round (nothing trained by this call) is timed from its checkpoint's history.
        runs = train_models.card_runs({}, result.history, result.epochs_run, wall)
        info = train_models.train_info(data, result, shipped, runs)
        shown = " ".join(a for a in argv if a not in ("--ship", args.name))
        info["dagger"] = {"args": shown, "check_queries": args.check_queries, "rounds": rounds}
        train_models.write_card(args.name, info, args.models, min(train_models.CARD_QUERIES, args.check_queries),
                                commit=commit)
    for row in rounds:
        nxt, p = row["next_queries"], row["planning"]
        print(f"round {row['round']}: training-workspace queries solved {100 * nxt['learner_success']:.1f} % "
              f"({nxt['queries']}), unseen {100 * p['success']:.1f} % of {p['queries']}, "
              f"val loss {row.get('best_val_loss', float('nan')):.5f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
