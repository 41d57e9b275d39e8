"""Write docs/results.md from the evaluations it reports, listing the commands that made
them: the paper suite with the default sampler backend (auto: every shipped model has its
native engine file), and its neural variants again on the TorchScript sampler, side by side;
then the extended suite (40 workspaces) pooled per family and seen/unseen; then the
complex-family models' training figures and planning checks from their cards
(models/*.json: ablations of the obstacle encoder and the node features, the baselines, the
DAgger rounds), and those ablations again on the paper suite's complex queries (ablation_evaluations).

    python scripts/results_doc.py --run    # runs the evaluations (EVALUATIONS, the ablations), then writes it
    python scripts/results_doc.py          # writes it from the evaluations already in results/

With --run it refuses a checkout with local changes to tracked inputs (the document names the
commit the evaluations ran on, and a "+dirty" one cannot be rebuilt).
"""
import argparse
import json
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from simpnet import eval as ev

ROOT = Path(__file__).resolve().parent.parent
#: The two evaluations the document reports, in order.
#: The extended suite's variants: the paper suite's default ones but IRRT* (1 s), which spends its
#: whole second on every one of the suite's 5,202 queries (5,202 s of planning); with --anytime, the
#: anytime ones too.
EXTENDED_VARIANTS = [v for v in ev.DEFAULT_VARIANTS if v != "informed-rrt-star-1s"]
EXTENDED_EVALUATION = ("simpnet eval --suite extended --anytime " + " ".join(f"--planner {v}" for v in EXTENDED_VARIANTS)
                       + " --workers 2 --out results --no-progress --no-resume")
EVALUATIONS = [
    "simpnet eval --suite paper --anytime --workers 2 --out results --no-progress --no-resume",
    "simpnet eval --suite paper --planner simpnet --planner simpnet-relaxedfk --planner mpnet "
    "--planner kg-planner --planner simpnet-hybrid --sampler-backend torchscript --workers 2 "
    "--out results/torchscript --no-progress --no-resume",
    EXTENDED_EVALUATION,
]
#: The suite ablation's evaluation of one model NAME (ablation_evaluations): models/ but NAME as
#: simpnet-complex, SIMPNet in paper mode on the paper suite.
ABLATION_EVALUATION = ("simpnet eval --suite paper --planner simpnet --models results/tmp/models-{name} --workers 2 "
                       "--out results/ablations/{name} --no-progress --no-resume")
#: The paper suite's complex environments, the suite ablation's table columns.
SUITE_ABLATION_ENVS = ["complex-seen", "complex-unseen", "complex-unseen-4obs", "complex-unseen-5obs",
                       "complex-unseen-6obs"]
#: What the document lists as the command that made it, and what that command runs.
COMMANDS = ["python scripts/results_doc.py --run", "# = these evaluations, then the document:", *EVALUATIONS,
            "# and, for the shipped simpnet-complex and every ablation NAME below, with models/ but NAME as "
            "simpnet-complex (symlinks in results/tmp/models-NAME):",
            ABLATION_EVALUATION.format(name="NAME")]
#: The complex-family models compared by their cards, and what each varies.
CARDS = [("simpnet-complex", "SIMPNet (shipped: concat encoder)"),
         ("simpnet-tokens-complex", "SIMPNet, tokens obstacle encoder"),
         ("simpnet-complex-mp2", "SIMPNet, 2 message-passing layers"),
         ("simpnet-complex-half", "SIMPNet, half the paths of every workspace"),
         ("simpnet-complex-3x", "SIMPNet, three times the paths of every workspace"),
         ("simpnet-complex-wide", "SIMPNet, the same number of paths over 100 workspaces"),
         ("simpnet-complex-seed1", "SIMPNet, training seed 1"),
         ("simpnet-relaxedfk-complex", "RelaxedFK (no forward kinematics)"),
         ("mpnet-complex", "MPNet"), ("kg-planner-complex", "KG-Planner")]


#: The ablations of SIMPNet on one data set (the oracle's, before DAgger), each against round 0
#: of simpnet-complex's DAgger run: the same config and data as the shipped model's first round.
ABLATIONS = [("simpnet-tokens-complex", "obstacle encoder: tokens (concat)"),
             ("simpnet-complex-mp2", "message-passing layers: 2 (1)"),
             ("simpnet-complex-half", "data: 500 paths per workspace (1,000)"),
             ("simpnet-complex-3x", "data: 3,000 paths per workspace (1,000), `data/oracle-3x`"),
             ("simpnet-complex-wide", "data: 100 workspaces x 100 paths (10 x 1,000), `data/oracle-wide`"),
             ("simpnet-complex-seed1", "training seed: 1 (0), the run-to-run noise")]
#: The ablation that changes only the training seed: its gap to round 0 is the run-to-run noise.
SEED_ABLATION = "simpnet-complex-seed1"


def before_dagger(info: dict) -> tuple:
    """An ablation's own figures before any DAgger round (training samples, best val MSE, planning
    check, rounds): its card's, or, for a model shipped after DAgger rounds, its run's round 0."""
    dagger = info.get("dagger")
    if not dagger:
        return info["train"]["n_train"], info["train"]["best_val_loss"], info["planning"], 0
    r0 = dagger["rounds"][0]
    return r0.get("n_train"), r0["best_val_loss"], r0["planning"], len(dagger["rounds"]) - 1


def dagger_rounds(name: str) -> int:
    """The DAgger rounds shipped model NAME's card records (0: none)."""
    dagger = json.loads((ROOT / "models" / f"{name}.json").read_text()).get("dagger")
    return len(dagger["rounds"]) - 1 if dagger else 0


def ablation_section() -> list[str]:
    base = json.loads((ROOT / "models" / "simpnet-complex.json").read_text()).get("dagger")
    if not base:
        return []
    r0 = base["rounds"][0]
    # Rows: (model name or None, label, varies, training samples, best val loss, planning check).
    rows = [(None, "simpnet-complex, DAgger round 0", "the paper's settings (concat, 1 layer, all paths)", None,
             r0["best_val_loss"], r0["planning"])]
    for name, what in ABLATIONS:
        path = ROOT / "models" / f"{name}.json"
        if path.is_file():
            n_train, loss, planning, rounds = before_dagger(json.loads(path.read_text()))
            rows.append((name, f"[{name}](../models/{name}.md)" + (", DAgger round 0" if rounds else ""), what,
                         n_train, loss, planning))
    out = ["### Ablations of SIMPNet (one data set)", "",
           "Each row changes one setting of round 0 (the oracle data set `data/oracle`, complex family, the "
           "same training config otherwise; the value in brackets is round 0's). Planning check: the cards' "
           "rule (unseen complex workspaces 1000 and 1001, pure neural mode, 5 s, spheres) with the number "
           "of queries shown; round 0's from `scripts/dagger.py`. Validation losses are on each run's own "
           "seeded 10 % of paths. A 200-query success has a standard error of about 3 points.", "",
           "| model | varies | training samples | best val MSE | unseen solved | hard solved | median T |",
           "|---|---|---|---|---|---|---|"]
    for _, label, what, n_train, loss, p in rows:
        hard = f"{100 * p['hard_success']:.1f} % of {p['hard_queries']}" if p.get("hard_success") is not None else ""
        out.append(f"| {label} | {what} | {n_train if n_train is not None else ''} | {loss:.5f} | "
                   f"{100 * p['success']:.1f} % of {p['queries']} | {hard} | {p['median_time'] * 1e3:.1f} ms |")
    seed = next((r for r in rows if r[0] == SEED_ABLATION), None)
    if seed is not None:
        out += ["", seed_reading(rows[0], seed, [r for r in rows[1:] if r is not seed])]
    return out + ["", *tool_point_note(), "", *suite_ablation_section()]


def ablation_models() -> list[str]:
    """The complex-family models of the suite ablation: the shipped one, then every ablation shipped."""
    names = ["simpnet-complex", *(name for name, _ in ABLATIONS)]
    return [n for n in names if (ROOT / "models" / f"{n}.pt").is_file()]


def ablation_evaluations() -> list[list[str]]:
    """The suite ablation's evaluations (COMMANDS' last line per model): each plans with models/
    but NAME as simpnet-complex, linked into results/tmp/models-NAME (rebuilt here)."""
    commands, names = [], ablation_models()
    for name in names:
        folder = ROOT / "results" / "tmp" / f"models-{name}"
        if folder.exists():
            for link in folder.iterdir():
                link.unlink()
        folder.mkdir(parents=True, exist_ok=True)
        for f in (ROOT / "models").iterdir():
            stem, _, ext = f.name.partition(".")
            source = ROOT / "models" / f"{name}.{ext}" if stem == "simpnet-complex" else f
            if stem == "simpnet-complex" or stem not in names:  # the other ablations are not linked
                (folder / f.name).symlink_to(source)
        commands.append(shlex.split(ABLATION_EVALUATION.format(name=name)))
    return commands


def suite_ablation_section() -> list[str]:
    """The ablation models on the paper suite's complex environments (paper mode, identical queries)."""
    rows = []
    for name in ablation_models():
        path = ROOT / "results" / "ablations" / name / "paper" / "results.json"
        if not path.is_file():
            continue
        summary = json.loads(path.read_text())["summary"]
        stats = [summary[env]["simpnet"] for env in SUITE_ABLATION_ENVS]
        solved = {s: sum(st[s]["solved"] for st in stats) for s in ("all", "hard")}
        total = {s: sum(st[s]["n"] for st in stats) for s in ("all", "hard")}
        rounds = dagger_rounds(name)
        what = (f"the shipped model (round 0's settings + {rounds} DAgger round(s))" if name == "simpnet-complex"
                else dict(ABLATIONS)[name] + (f" + {rounds} DAgger round(s)" if rounds else ""))
        rows.append((name, solved, total, f"| [{name}](../models/{name}.md) | {what} | "
                     + " | ".join(f"{st['all']['S']:.1f} ({st['hard']['S']:.1f})" for st in stats)
                     + f" | {100 * solved['all'] / total['all']:.1f} % of {total['all']} | "
                     f"{100 * solved['hard'] / total['hard']:.1f} % of {total['hard']} |"))
    if not rows:
        return []
    best = {s: max(rows, key=lambda r: r[1][s])[0] for s in ("all", "hard")}
    shipped = next((r for r in rows if r[0] == "simpnet-complex"), None)
    gaps = {s: (max(r[1][s] for r in rows) - shipped[1][s]) * 100 / shipped[2][s] for s in ("all", "hard")} \
        if shipped else None
    return ["### Ablations on the paper suite (identical queries)", "",
            "The shipped simpnet-complex and each ablation above, planned as SIMPNet in paper mode on the paper "
            "suite's five complex environments (`results/ablations/NAME`, the last command at the top): the same "
            f"{total['all']} queries ({total['hard']} hard) and re-check for every model, five times the planning "
            "check's queries. A model shipped after DAgger rounds replaced its round 0's file (those figures are not kept). S all (S hard), %.",
            "", "| model | varies | " + " | ".join(SUITE_ABLATION_ENVS) + " | all | hard |",
            "|---|---|" + "---|" * (len(SUITE_ABLATION_ENVS) + 2), *(r[3] for r in rows), "",
            f"Reading: most solved, all queries: {best['all']}; hard queries: {best['hard']}"
            + (f"; the shipped model solves {gaps['all']:.1f} and {gaps['hard']:.1f} points fewer." if gaps else ".")
            + " The 4-, 5- and 6-obstacle environments are the complex unseen layout with fewer obstacles, so the "
            "queries are not independent draws; two models differing by a few points here are not ranked.", ""]


def seed_reading(base: tuple, seed: tuple, others: list[tuple]) -> str:
    """What the seed row says about the others (rows as in ablation_section)."""
    loss_gap = abs(seed[4] - base[4])
    success_gap = 100 * abs(seed[5]["success"] - base[5]["success"])
    wider = [r[0] for r in others if 100 * abs(r[5]["success"] - base[5]["success"]) > success_gap]
    loss_out = [f"{r[0]} ({r[4] - base[4]:+.5f})" for r in others if abs(r[4] - base[4]) > loss_gap]
    return (f"Reading: the two seeds of the same settings differ by {loss_gap:.5f} in validation MSE and "
            f"{success_gap:.1f} points in unseen success. "
            + (f"Success differs by more for {', '.join(wider)}. " if wider
               else "No ablation's success differs from round 0's by more than that. ")
            + (f"Validation MSE differs by more for {', '.join(loss_out)}. " if loss_out else "")
            + "One run per setting and 200 queries cannot rank these settings by planning success (see the "
            "suite ablation below for 1,000 queries), so the shipped default stays the paper's settings "
            "(concat encoder, one message-passing layer) on the default data set.")


def tool_point_note(states: int = 1000) -> list[str]:
    """Why the tool-point node ablation is not trained on the UR5e: measured on random states."""
    import numpy as np

    import simpnet

    robot = simpnet.Robot.ur5e()
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (states, robot.dof))
    x = robot.joint_positions_batch(q).reshape(states, robot.dof, 3)
    tip = np.stack([robot.ee_position(row) for row in q])
    gap = float(np.abs(tip - x[:, -1]).max())
    spread = [float(np.ptp(x[:, i], axis=0).max()) for i in range(robot.dof)]
    fixed = [i for i, v in enumerate(spread) if v < 1e-9]
    return [f"Tool-point node: not trained. On the UR5e as shipped (no gripper), the tool point (`{robot.tip_link}`) "
            f"is node {robot.dof - 1}'s position, the last joint's origin: at most {gap:.1e} m apart over {states} "
            "random states, so a tool-point node would repeat node "
            f"{robot.dof - 1}. The node positions that never move are those of joints {fixed} (the base and "
            "shoulder origins lie on the first axis). A robot with a tool beyond its last joint (the Panda's hand) "
            "would give the ablation something to test; no Panda data set is collected."]


#: The variants whose paths are compared with Bi-RRT's (1 s) query by query.
COST_VARIANTS = ["simpnet", "simpnet-anytime", "simpnet-hybrid", "simpnet-anytime-hybrid", "informed-rrt-star-1s"]


def _reference_words(reference: str) -> str:
    from simpnet.eval.variants import reseeded

    draws = reseeded(reference)
    return (f"{reference} planned each query {len(draws)} times ({', '.join(draws)}: seeds of their own), "
            f"and a query's {reference} cost is the median over its solved draws (one draw's cost varies too much "
            "for a per-query ratio: `simpnet.eval.variants.REFERENCE_SEEDS`)")


def cost_section(records: list[dict], run_dir: str = "results/paper") -> list[str]:
    """``records``: the runs of ``run_dir`` (``load_runs``)."""
    from simpnet.eval.metrics import cost_ratios, pool_draws
    from simpnet.eval.variants import COST_REFERENCE as reference, VARIANTS

    records = pool_draws(records)
    out = [f"## Path cost against {VARIANTS[reference].label} ({reference}), query by query", "",
           f"From `{run_dir}/runs.jsonl` (the paper suite above): for each query both solved, the variant's "
           f"cost over {reference}'s (unwrapped joint-space L2 of the returned paths, both simplified as their "
           f"planners return them); the median over those queries, their count, and the share at or below 0.8. "
           f"{_reference_words(reference)}.",
           "", "| environment | variant | hard: median ratio (queries) | hard: share <= 0.8 | all: median ratio (queries) |",
           "|---|---|---|---|---|"]
    for variant in COST_VARIANTS:
        ratios = cost_ratios(records, variant, reference)
        for env, subsets in ratios.items():
            h, a = subsets.get("hard"), subsets.get("all")
            out.append(f"| {env} | {VARIANTS[variant].label} | "
                       + (f"{h['median']:.3f} ({h['n']}) | {100 * h['share_at_most_0.8']:.0f} %" if h else " | ")
                       + " | " + (f"{a['median']:.3f} ({a['n']})" if a else "") + " |")
    return out + [""]


#: The hybrids that issue 16's criterion holds against RRTConnect (the same queries, checker and
#: resolution): all solved, median time at most RRTConnect's, median per-query cost at most 0.8x.
HYBRID_VARIANTS = ["simpnet-anytime-hybrid", "simpnet-hybrid"]


def hybrid_section(records: list[dict], run_dir: str = "results/paper") -> list[str]:
    """``records``: the runs of ``run_dir`` (``load_runs``)."""
    from simpnet.eval.metrics import cost_ratios, pool_draws, summarize
    from simpnet.eval.variants import COST_REFERENCE as reference, VARIANTS

    records = pool_draws(records)
    stats = summarize(records)
    out = [f"## The hybrids against {VARIANTS[reference].label} ({reference}), query by query", "",
           f"From `{run_dir}/runs.jsonl` (the paper suite above): success and median planning time of each on "
           f"the same queries ({reference}'s over all its draws), and the median over the queries both solved "
           f"of the hybrid's cost over {reference}'s. {_reference_words(reference)}. The goal (issue 16): all "
           "solved, time ratio at most 1, cost ratio at most 0.8.", "",
           f"| environment | variant | subset (queries) | S | S of {reference} | median T | median T of {reference} "
           "| T ratio | median cost ratio (queries) |", "|---|---|---|---|---|---|---|---|---|"]
    for variant in HYBRID_VARIANTS:
        ratios = cost_ratios(records, variant, reference)
        for env in sorted(stats):
            if variant not in stats[env] or reference not in stats[env]:
                continue
            for subset in ("hard", "all"):
                a, b = stats[env][variant][subset], stats[env][reference][subset]
                c = ratios.get(env, {}).get(subset)
                if not a["n"] or not b["n"]:
                    continue
                out.append(f"| {env} | {VARIANTS[variant].label} | {subset} ({a['n']}) | {a['S']:.1f} | {b['S']:.1f} | "
                           f"{a['T_median'] * 1e3:.2f} ms | {b['T_median'] * 1e3:.2f} ms | "
                           f"{a['T_median'] / b['T_median']:.2f} | "
                           + (f"{c['median']:.3f} ({c['n']})" if c else "") + " |")
    return out + [""]


def extended_section(run_dir: str = "results/extended") -> list[str]:
    """The extended suite (EVALUATIONS' last), its workspaces pooled per family and seen/unseen:
    every query of the ten workspaces of a group counts once (S, median T over all of them; the
    reference's draws pooled as in hybrid_section), and each variant's median per-query cost
    ratio against the reference on the hard queries."""
    from simpnet.eval.metrics import cost_ratios, pool_draws, summarize
    from simpnet.eval.records import read_header
    from simpnet.eval.variants import COST_REFERENCE as reference, VARIANTS, tabled

    folder = ROOT / run_dir
    if not (folder / "config.json").is_file():
        return []
    header = read_header(folder)
    envs = header["environments"]
    group = {e["name"]: f"{e['family']}-{'seen' if e['seen'] else 'unseen'}" for e in envs}
    index = {e["name"]: i for i, e in enumerate(envs)}
    # A query's identity across the pooled workspaces: (workspace, query) as one number.
    runs = ev.load_runs(folder)
    records = [{**r, "environment": group[r["environment"]], "query": index[r["environment"]] * 100_000 + r["query"]}
               for r in pool_draws(runs) if r["environment"] in group]
    stats = summarize(records)
    sizes = {g: sum(1 for e in envs if group[e["name"]] == g) for g in set(group.values())}
    minutes = sum(i["seconds"] for i in header.get("invocations", [])) / 60
    out = ["## The extended suite, pooled over its workspaces", "",
           f"`{run_dir}/runs.jsonl` (the last evaluation command at the top): {len(records)} runs at commit "
           f"{header.get('commit')}, {minutes:.1f} min of wall time on this machine; the suite's every seen "
           "workspace (seeds 0..9) and ten unseen ones (seeds 1000..1009) of both families, each with 50 "
           "uniform queries (all) and hard ones added until it holds 100. Per group the queries of its "
           f"workspaces pooled: S (%) and median T over all of them, all (hard); cost: the median over the "
           f"hard queries both solved of the variant's cost over {reference}'s ({_reference_words(reference)}).",
           "", f"| group (workspaces) | variant | S all | S hard | median T hard | T hard / {reference}'s | "
           "hard: median cost ratio (queries) |", "|---|---|---|---|---|---|---|"]
    shown = tabled(header["variants"])
    ratios = {v: cost_ratios(records, v, reference) for v in shown if v != reference}
    for g in sorted(stats):
        ref = stats[g].get(reference, {}).get("hard")
        for variant in shown:
            if variant not in stats[g]:
                continue
            a, h = stats[g][variant]["all"], stats[g][variant]["hard"]
            c = ratios[variant].get(g, {}).get("hard") if variant in ratios else None
            t_ratio = (f"{h['T_median'] / ref['T_median']:.2f}" if ref and ref["T_median"] and h["T_median"] is not None
                       else "")
            out.append(f"| {g} ({sizes[g]}) | {VARIANTS[variant].label} | {a['S']:.1f} | {h['S']:.1f} | "
                       f"{h['T_median'] * 1e3:.2f} ms | {t_ratio} | " + (f"{c['median']:.3f} ({c['n']})" if c else "")
                       + " |")
    return out + ["", unsolved_note(runs), ""]


def unsolved_note(records: list[dict]) -> str:
    """The queries no run of any variant solved, per workspace: S's ceiling there."""
    solved: dict[tuple[str, int], bool] = {}
    for r in records:
        key = (r["environment"], r["query"])
        solved[key] = solved.get(key, False) or bool(r["solved"])
    per: dict[str, int] = {}
    for (env, _), ok in sorted(solved.items()):
        if not ok:
            per[env] = per.get(env, 0) + 1
    if not per:
        return "Every query was solved by some variant."
    where = ", ".join(f"{n} of {sum(1 for k in solved if k[0] == env)} in {env}" for env, n in per.items())
    return (f"Queries no variant solved (five Bi-RRT draws of 1 s, the neural ones up to 5 s): {sum(per.values())}: "
            f"{where}; no group's S can pass 100 % less their share.")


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
    return out + ablation_section()


def run_evaluations() -> None:
    """Runs EVALUATIONS from the repository root with this interpreter's `simpnet`; stops at the
    first that fails. Refuses a checkout with local changes (git_commit's "+dirty")."""
    from simpnet._provenance import git_commit

    commit = git_commit(short=True, where=ROOT)
    if commit is None or commit.endswith("+dirty"):
        sys.exit(f"results_doc.py --run: the checkout at {ROOT} is {commit or 'not a git checkout'}; commit or "
                 "stash the changes first, so that docs/results.md names the commit its figures came from")
    simpnet_cli = Path(sys.executable).with_name("simpnet")
    for command in EVALUATIONS:
        argv = shlex.split(command)
        if argv[0] == "simpnet" and simpnet_cli.is_file():
            argv[0] = str(simpnet_cli)
        print("+", command, flush=True)
        subprocess.run(argv, cwd=ROOT, check=True)
        if command == EXTENDED_EVALUATION:
            drop_bulk(ROOT / "results" / "extended")
    for argv in ablation_evaluations():
        print("+", shlex.join(argv), flush=True)
        if simpnet_cli.is_file():
            argv[0] = str(simpnet_cli)
        subprocess.run(argv, cwd=ROOT, check=True)
        drop_bulk(ROOT / argv[argv.index("--out") + 1] / "paper")


def drop_bulk(run: Path) -> None:
    """The document reads the run's results.json and runs.jsonl: its figures and OMPL logs (megabytes
    for the extended suite's 40 workspaces) are not kept."""
    shutil.rmtree(run / "figures", ignore_errors=True)
    shutil.rmtree(run / "ompl", ignore_errors=True)
    (run / f"{run.name}.ompl.log").unlink(missing_ok=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--run", action="store_true", help="run the evaluations first (about 15 min on 2 cores)")
    if parser.parse_args().run:
        run_evaluations()
    doc = ev.write_results_doc(["results/paper", "results/torchscript/paper"], "docs/results.md",
                               command=COMMANDS)
    records = ev.load_runs(ROOT / "results" / "paper")  # read once for both query-by-query sections
    Path(doc).write_text(Path(doc).read_text().rstrip("\n") + "\n\n"
                         + "\n".join(cost_section(records) + hybrid_section(records) + extended_section()
                                   + card_section()))
    print(doc)
