"""Write docs/results.md from the two evaluations it reports, listing the commands that made
them: the paper suite with the default sampler backend (auto: every shipped model has its
native engine file), and its neural variants again on the TorchScript sampler, side by side;
then the complex-family models' training figures and planning checks from their cards
(models/*.json: ablations of the obstacle encoder and the node features, the baselines, the
DAgger rounds).

    python scripts/results_doc.py          # after the two commands in COMMANDS
"""
import json
from pathlib import Path

from simpnet import eval as ev

ROOT = Path(__file__).resolve().parent.parent
COMMANDS = [
    "simpnet eval --suite paper --anytime --workers 2 --out results --no-progress --no-resume",
    "simpnet eval --suite paper --planner simpnet --planner simpnet-relaxedfk --planner mpnet "
    "--planner kg-planner --planner simpnet-hybrid --sampler-backend torchscript --workers 2 "
    "--out results/torchscript --no-progress --no-resume",
    "python scripts/results_doc.py",
]
#: The complex-family models compared by their cards, and what each varies.
CARDS = [("simpnet-complex", "SIMPNet (shipped: concat encoder)"),
         ("simpnet-tokens-complex", "SIMPNet, tokens obstacle encoder"),
         ("simpnet-relaxedfk-complex", "RelaxedFK (no forward kinematics)"),
         ("mpnet-complex", "MPNet"), ("kg-planner-complex", "KG-Planner")]


def card_section() -> list[str]:
    rows, dagger = [], None
    for name, what in CARDS:
        path = ROOT / "models" / f"{name}.json"
        if not path.is_file():
            continue
        info = json.loads(path.read_text())
        t, p = info["train"], info["planning"]
        data = f"`{t['data_hash']}`" + (f" + {len(t['extra_roots'])} DAgger round(s)" if t.get("extra_roots") else "")
        rows.append(f"| [{name}](../models/{name}.md) | {what} | {data} | {t['n_train']} | {t['epochs']} | "
                    f"{t['best_val_loss']:.4f} | {100 * p['success']:.0f} % of {p['queries']} | "
                    f"{p['median_time'] * 1e3:.1f} ms | {p.get('commit', '')} |")
        dagger = dagger or info.get("dagger")
    out = ["## Model cards: ablations, baselines, DAgger", "",
           "From `models/<name>.json` (`python scripts/train_models.py <name>`; the card's planning check: "
           "unseen complex workspaces 1000 and 1001, pure neural mode, 5 s, spheres). Data: the hash of the "
           "data set(s) trained on; models with different hashes were trained on different collections, so "
           "compare their validation losses within one hash only.", "",
           "| model | varies | data | training samples | epochs | best val MSE | check solved | check median T | check commit |",
           "|---|---|---|---|---|---|---|---|---|", *rows, ""]
    if dagger:
        out += ["### DAgger rounds of simpnet-complex", "",
                f"`python scripts/dagger.py simpnet-complex {dagger['args']}`: each round's model planned fresh "
                "queries in the ten training workspaces (pure neural, paper mode); the oracle's paths of its "
                "failures were added and the model retrained from scratch; the unseen check is "
                f"{dagger['check_queries']} queries.", "",
                "| round | paths added | training-workspace queries solved | unseen solved | unseen median T | best val MSE |",
                "|---|---|---|---|---|---|"]
        for r in dagger["rounds"]:
            n, p = r["next_queries"], r["planning"]
            loss = f"{r['best_val_loss']:.4f}" if r.get("best_val_loss") is not None else ""
            out.append(f"| {r['round']} | {r.get('paths_added', 0)} | {100 * n['learner_success']:.1f} % of "
                       f"{n['queries']} | {100 * p['success']:.1f} % | {p['median_time'] * 1e3:.1f} ms | {loss} |")
        out.append("")
    return out


if __name__ == "__main__":
    doc = ev.write_results_doc(["results/paper", "results/torchscript/paper"], "docs/results.md",
                               command=COMMANDS)
    Path(doc).write_text(Path(doc).read_text().rstrip("\n") + "\n\n" + "\n".join(card_section()))
    print(doc)
