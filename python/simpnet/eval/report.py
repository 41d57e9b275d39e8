"""Reports of an evaluation: the paper's Tables I-III (Markdown and CSV, the paper's figures
beside ours), ``results.json``, OMPL benchmark logs, figures, and ``docs/results.md``.

Everything here reads a run folder (``config.json`` + ``runs.jsonl``), so a report can be
rewritten without planning again: ``write_report(run_dir)``.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from typing import Any, Sequence

from simpnet._atomic import atomic_write_text
from simpnet._paths import inside
from simpnet._provenance import git_commit
from simpnet.eval import figures, ompl_log
from simpnet.eval.metrics import SUBSETS, summarize
from simpnet.eval.paper import PAPER_PLANNER, PAPER_TABLE2_PAIR, PAPER_TABLE2_S, PAPER_TABLE3_S, paper_figure
from simpnet.eval.records import CONFIG_FILE, RUNS_FILE, current_runs, read_header
from simpnet.eval.suites import SOLVABLE_RULE
from simpnet.eval.variants import (ANYTIME_HYBRID_WAIT, ANYTIME_VARIANT, COST_REFERENCE, MPNET_REPLAN_ROUNDS,
                                   CHECKED_VARIANT, REFERENCE_SEEDS, ROUNDS_VARIANT, VARIANTS, runs_here, tabled)
from simpnet.neural import DEFAULT_CORNER_CUTS, DEFAULT_PROPOSALS, DEFAULT_REPLAN_ATTEMPTS, DEFAULT_SHORTCUT_ROUNDS

__all__ = ["RESULTS_FILE", "load_report", "write_report", "write_results_doc"]

RESULTS_FILE = "results.json"

_TABLE1_COLUMNS = ("subset", "environment", "variant", "planner", "n", "solved", "S", "T_mean", "T_std",
                   "T_median", "C_mean", "C_std", "checks_mean", "checks_median", "fine_check_failures",
                   "errors", "time_limit_mean", "cpu_mean", "paper_T", "paper_C", "paper_S", "T_over_paper_T", "note")


def _num(v: Any, digits: int = 2) -> str:
    if v is None:
        return "-"
    return f"{v:.{digits}f}"


def _time(v: Any) -> str:
    if v is None:
        return "-"
    if v >= 1:
        return f"{v:.2f}"
    if v >= 0.01:
        return f"{v:.3f}"
    return f"{v:.4f}"


def _pm(mean: Any, std: Any, fmt: Any = _num) -> str:
    if mean is None:
        return "-"
    return f"{fmt(mean)} ± {fmt(std)}"


def _label(variant: str, config: dict[str, Any], env: str | None = None) -> str:
    v = VARIANTS[variant]
    fixed = config["config"]["fixed_budget"]
    if v.budget == "fixed":
        return f"{v.label.replace(' (fixed)', '')} ({fixed:g} s)"
    if v.budget == "simpnet-mean":
        if env is not None and env in config.get("budget_fallback", []):
            return f"{v.label} ({fixed:g} s: no SIMPNet T)"
        return f"{v.label} (SIMPNet's T)"
    return v.label


def _skipped(config: dict[str, Any], env: dict[str, Any], variant: str) -> str | None:
    v = VARIANTS[variant]
    if v.neural and config["models"].get(f"{v.planner}-{env['model_family']}") is None:
        return f"skipped: no {v.planner}-{env['model_family']}.pt model"
    return None


def _env_variants(config: dict[str, Any], env: dict[str, Any]) -> list[str]:
    return [v for v in tabled(config["variants"]) if runs_here(v, env["planners"])]


def _csv(rows: list[dict[str, Any]], columns: Sequence[str]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})
    return buf.getvalue()


# -- tables --------------------------------------------------------------------------------------

def _table1(config: dict[str, Any], summary: dict[str, Any]) -> tuple[str, list[dict[str, Any]]]:
    envs = [e for e in config["environments"] if "I" in e["tables"]]
    rows: list[dict[str, Any]] = []
    md = ["## Table I: every planner, per environment", "",
          "T: planning time (s), mean ± std and median, failures included. C: cost of the solved "
          "paths (joint-space L2, rad), mean ± std. S: solved (%), after the evaluator's re-check "
          f"at {config['config']['validate_resolution']:g} rad. Checks: collision checks per plan "
          "(mean). Fine fails: paths the planner returned that failed only the re-check. Limit: the "
          "time limit (budget rule: SIMPNet's mean T here; a plan may overrun it by its final "
          "path simplification). Paper: "
          "the paper's T / C / S (Python, ROS/MoveIt, i7-1355U). Ratio: our T / the paper's T.", ""]
    for subset in SUBSETS:
        md += [f"### {'All queries' if subset == 'all' else 'Hard queries (direct segment collides)'}", ""]
        head = ["Environment", "Planner", "Limit (s)", "T (s)", "T median", "C", "S (%)", "Checks",
                "Fine fails"]
        if subset == "all":
            head += ["Paper T", "Paper C", "Paper S", "T / paper T"]
        md += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for env in envs:
            n_sub = env.get("n_all", env["n_queries"]) if subset == "all" else env["n_hard"]
            for variant in _env_variants(config, env):
                stats = summary.get(env["name"], {}).get(variant, {}).get(subset)
                note = _skipped(config, env, variant)
                paper = paper_figure(variant, env["name"]) if subset == "all" else None
                ratio = (stats["T_mean"] / paper.T if stats and paper and paper.T and stats["T_mean"]
                         is not None else None)
                name = f"{env['name']} ({n_sub})"
                label = _label(variant, config, env["name"])
                if stats is None or stats["n"] == 0:
                    why = note or ("no hard queries" if n_sub == 0 else "not run")
                    cells = [name, label, "", why, "", "", "", "", ""]
                else:
                    cells = [name, label, _time(stats["time_limit_mean"]),
                             _pm(stats["T_mean"], stats["T_std"], _time),
                             _time(stats["T_median"]), _pm(stats["C_mean"], stats["C_std"]),
                             _num(stats["S"], 1), _num(stats["checks_mean"], 0),
                             str(stats["fine_check_failures"])]
                if subset == "all":
                    cells += [_num(paper.T) if paper and paper.T is not None else "",
                              _num(paper.C) if paper and paper.C is not None else "",
                              _num(paper.S, 0) if paper and paper.S is not None else "",
                              _num(ratio, 3) if ratio is not None else ""]
                md.append("| " + " | ".join(cells) + " |")
                row = {"subset": subset, "environment": env["name"], "variant": variant,
                       "planner": label, "note": note}
                if stats:
                    row.update({k: stats[k] for k in _TABLE1_COLUMNS if k in stats})
                if paper:
                    row.update(paper_T=paper.T, paper_C=paper.C, paper_S=paper.S, T_over_paper_T=ratio)
                rows.append(row)
        md.append("")
    return "\n".join(md), rows


def _table2(config: dict[str, Any], summary: dict[str, Any]) -> tuple[str, list[dict[str, Any]]]:
    envs = [e for e in config["environments"] if "II" in e["tables"]]
    pair = PAPER_TABLE2_PAIR
    md = ["## Table II: SIMPNet vs RelaxedFK-SIMPNet", "",
          "| Subset | Environment | SIMPNet T (s) | SIMPNet S (%) | RelaxedFK T (s) | RelaxedFK S (%) "
          "| Paper SIMPNet S | Paper RelaxedFK S |", "|" + "---|" * 8]
    rows = []
    for subset in SUBSETS:
        for env in envs:
            row: dict[str, Any] = {"subset": subset, "environment": env["name"]}
            cells = [subset, env["name"]]
            for variant, key in zip(pair, ("simpnet", "relaxedfk")):
                stats = summary.get(env["name"], {}).get(variant, {}).get(subset)
                if stats is None or stats["n"] == 0:
                    note = (_skipped(config, env, variant) if variant in config["variants"] else "not run")
                    cells += [note or "not run", ""]
                    row[f"{key}_note"] = note or "not run"
                else:
                    cells += [_pm(stats["T_mean"], stats["T_std"], _time), _num(stats["S"], 1)]
                    row.update({f"{key}_T_mean": stats["T_mean"], f"{key}_T_std": stats["T_std"],
                                f"{key}_S": stats["S"], f"{key}_n": stats["n"]})
            p1 = paper_figure(PAPER_PLANNER, env["name"]) if subset == "all" else None
            p2 = PAPER_TABLE2_S.get(env["name"]) if subset == "all" else None
            cells += [_num(p1.S, 0) if p1 else "", _num(p2, 0) if p2 is not None else ""]
            row.update(paper_simpnet_S=p1.S if p1 else None, paper_relaxedfk_S=p2)
            md.append("| " + " | ".join(cells) + " |")
            rows.append(row)
    md.append("")
    columns = ["subset", "environment", "simpnet_n", "simpnet_T_mean", "simpnet_T_std", "simpnet_S",
               "simpnet_note", "relaxedfk_n", "relaxedfk_T_mean", "relaxedfk_T_std", "relaxedfk_S",
               "relaxedfk_note", "paper_simpnet_S", "paper_relaxedfk_S"]
    return "\n".join(md), [{k: r.get(k) for k in columns} for r in rows]


#: Table III's columns beside the paper mode, where their variant ran: (variant, heading, key suffix).
TABLE3_EXTRA = ((ROUNDS_VARIANT, f"{MPNET_REPLAN_ROUNDS} rounds", "rounds"), (CHECKED_VARIANT, "checked steps", "checked"), (ANYTIME_VARIANT, "anytime", "anytime"))


def _table3(config: dict[str, Any], summary: dict[str, Any]) -> tuple[str, list[dict[str, Any]]]:
    envs = sorted((e for e in config["environments"] if "III" in e["tables"]), key=lambda e: e["n_objects"])
    # SIMPNet's other modes beside the paper mode, where they ran (simpnet eval --anytime adds anytime).
    extras = [x for x in TABLE3_EXTRA if x[0] in config["variants"]]
    extra = "".join(f" S all, {head} (%) | S hard, {head} (%) |" for _, head, _ in extras)
    md = ["## Table III: the complex-trained SIMPNet by obstacle count", "",
          "| Obstacles | Environment | S all (%) | S hard (%) | T (s) | Queries (hard) | Paper S |" + extra,
          "|" + "---|" * (7 + 2 * len(extras))]
    rows = []
    for env in envs:
        more, late_s = "", {}
        for variant, _, key in extras:
            late = summary.get(env["name"], {}).get(variant)
            if late and late["all"]["n"]:
                late_s.update({f"S_{key}": late["all"]["S"], f"S_hard_{key}": late["hard"]["S"]})
                more += f" {_num(late['all']['S'], 1)} | {_num(late['hard']['S'], 1)} |"
            else:
                more += " not run | |"
        stats = summary.get(env["name"], {}).get(PAPER_PLANNER)
        paper = PAPER_TABLE3_S.get(env["n_objects"])
        if stats is None or stats["all"]["n"] == 0:
            note = _skipped(config, env, PAPER_PLANNER) or "not run"
            md.append(f"| {env['n_objects']} | {env['name']} | {note} | | | {env.get('n_all', env['n_queries'])} "
                      f"({env['n_hard']}) | {_num(paper, 0)} |" + more)
            rows.append({"n_objects": env["n_objects"], "environment": env["name"], "note": note,
                         "paper_S": paper, **late_s})
            continue
        a, h = stats["all"], stats["hard"]
        md.append(f"| {env['n_objects']} | {env['name']} | {_num(a['S'], 1)} | {_num(h['S'], 1)} | "
                  f"{_pm(a['T_mean'], a['T_std'], _time)} | {a['n']} ({h['n']}) | {_num(paper, 0)} |" + more)
        rows.append({"n_objects": env["n_objects"], "environment": env["name"], "n": a["n"],
                     "n_hard": h["n"], "S": a["S"], "S_hard": h["S"], "T_mean": a["T_mean"],
                     "T_std": a["T_std"], "note": None, "paper_S": paper, **late_s})
    md.append("")
    drops = [(label, rows[0].get(key), rows[-1].get(key)) for label, key in
             [("the paper mode", "S"), *((head, f"S_{key}") for _, head, key in extras)]] if len(rows) > 1 else []
    drops = [f"{label} {_num(first - last, 1)}" for label, first, last in drops if first is not None and last is not None]
    if drops:
        md += [f"Drop in S (all) from {rows[0]['n_objects']} to {rows[-1]['n_objects']} obstacles, in points: "
               + ", ".join(drops) + f" (the paper's: {_num(PAPER_TABLE3_S.get(rows[0]['n_objects']), 0)} -> "
               f"{_num(PAPER_TABLE3_S.get(rows[-1]['n_objects']), 0)}).", ""]
    columns = ["n_objects", "environment", "n", "n_hard", "S", "S_hard", "T_mean", "T_std", "note", "paper_S",
               *(f"{s}_{key}" for _, _, key in extras for s in ("S", "S_hard"))]
    return "\n".join(md), [{k: r.get(k) for k in columns} for r in rows]


# -- the report ----------------------------------------------------------------------------------

def load_report(run_dir: str | os.PathLike) -> dict[str, Any]:
    """``run_dir/results.json`` as written by :func:`write_report`."""
    path = Path(run_dir) / RESULTS_FILE
    if not path.is_file():
        raise FileNotFoundError(f"run_dir: no {RESULTS_FILE} in '{run_dir}' (run write_report first)")
    return json.loads(path.read_text(encoding="utf-8"))


def write_report(run_dir: str | os.PathLike, suite: Any = None) -> dict[str, Any]:
    """Write the tables, results.json, OMPL logs and figures of the run folder ``run_dir``.

    Returns the content of ``results.json``: the run's config, the summary (environment ->
    variant -> subset -> metrics, see ``simpnet.eval.metrics``), the notes and the file names.
    ``suite`` is unused (kept for callers holding one); everything comes from the folder.
    """
    run_dir = Path(run_dir)
    config = read_header(run_dir)
    env_names = [e["name"] for e in config["environments"]]
    records = [r for r in current_runs(run_dir) if r["environment"] in env_names
               and r["variant"] in VARIANTS]
    summary = summarize(records)
    files: dict[str, str] = {}
    tables_md = [f"# Evaluation: suite {config['fingerprint']['suite']}"
                 f"{' (quick)' if config.get('quick') else ''}", ""]
    if config.get("notes"):
        tables_md += ["Notes:", ""] + [f"- {n}" for n in config["notes"]] + [""]
    table_rows: dict[str, list[dict[str, Any]]] = {}
    for key, build, columns in (("table1", _table1, _TABLE1_COLUMNS), ("table2", _table2, None),
                                ("table3", _table3, None)):
        wanted = {"table1": "I", "table2": "II", "table3": "III"}[key]
        if not any(wanted in e["tables"] for e in config["environments"]):
            continue
        if key == "table2" and not set(PAPER_TABLE2_PAIR) & set(config["variants"]):
            continue
        md, rows = build(config, summary)
        table_rows[key] = rows
        atomic_write_text(run_dir / f"{key}.md", md + "\n")
        atomic_write_text(run_dir / f"{key}.csv", _csv(rows, columns or list(rows[0]) if rows else []))
        files[key] = f"{key}.md"
        tables_md.append(md)
    atomic_write_text(run_dir / "tables.md", "\n".join(tables_md) + "\n")
    files["tables"] = "tables.md"

    # OMPL benchmark logs: the whole suite in one experiment, and one per environment.
    labels = {v: _label(v, config) for v in config["variants"]}
    settings = {v: {"planner VARCHAR": VARIANTS[v].planner, "budget VARCHAR": VARIANTS[v].budget,
                    "plan_resolution REAL": config["config"]["plan_resolution"],
                    "validate_resolution REAL": config["config"]["validate_resolution"]}
                for v in config["variants"]}
    common = dict(variants=config["variants"], environments=env_names, settings=settings,
                  setup=json.dumps({"suite": config["fingerprint"], "models": config["models"]}, indent=1),
                  host=config.get("host", "unknown"), cpu=f"{config.get('cpu', '')} "
                  f"({config.get('cpu_count')} cores, {config.get('workers')} workers)",
                  date=config.get("started", ""), seed=config["config"]["seed"],
                  total_time=float(sum(i["seconds"] for i in config.get("invocations", [])) or
                                   config.get("last_run_seconds", 0.0)))
    suite_name = config["fingerprint"]["suite"]
    suite_log = inside(run_dir, f"{suite_name}.ompl.log", f"{CONFIG_FILE}: fingerprint['suite']")
    ompl_log.write_log(suite_log, suite_name, records, **common)
    files["ompl_log"] = suite_log.name
    for env in env_names:
        ompl_log.write_log(inside(run_dir / "ompl", f"{env}.log", f"{CONFIG_FILE}: environments' name"),
                           f"{suite_name}/{env}", [r for r in records if r["environment"] == env], **common)

    # Figures.
    fig_dir = run_dir / "figures"
    t1 = [e["name"] for e in config["environments"] if "I" in e["tables"]]
    if t1 and records:
        for subset in SUBSETS:
            figures.plot_time_vs_success(records, t1, tabled(config["variants"]), labels,
                                         fig_dir / f"time_vs_success_{subset}.png", subset=subset)
        figures.plot_cost_distributions(records, t1, tabled(config["variants"]), labels, fig_dir / "cost.png")
        files["figures"] = "figures/"
    t3 = table_rows.get("table3", [])
    if any(r.get("S") is not None for r in t3):
        series = {"SIMPNet, all": [(r["n_objects"], r["S"]) for r in t3 if r.get("S") is not None],
                  "SIMPNet, hard": [(r["n_objects"], r["S_hard"]) for r in t3 if r.get("S_hard") is not None]}
        for _, head, key in TABLE3_EXTRA:
            if any(r.get(f"S_{key}") is not None for r in t3):
                series[f"SIMPNet {head}, all"] = [(r["n_objects"], r[f"S_{key}"]) for r in t3
                                                  if r.get(f"S_{key}") is not None]
        figures.plot_success_vs_obstacles(
            series,
            fig_dir / "success_vs_obstacles.png", paper=dict(PAPER_TABLE3_S))
    timed = [r for r in records if r.get("cpu_time")]
    contention = (sum(r["planning_time"] for r in timed) / sum(r["cpu_time"] for r in timed)
                  if timed else None)
    results = {"format": "simpnet.eval.results", "version": 1, "config": config, "summary": summary,
               "tables": table_rows, "files": files, "runs": len(records),
               "wall_over_cpu": contention}
    atomic_write_text(run_dir / RESULTS_FILE, json.dumps(results, indent=1, allow_nan=False) + "\n")
    return results


# -- docs/results.md -----------------------------------------------------------------------------

def default_command(config: dict[str, Any]) -> str:
    """The ``simpnet eval`` command line that reproduces the run of ``config``."""
    c = config["config"]
    parts = ["simpnet eval", f"--suite {config['fingerprint']['suite']}"]
    if config.get("quick"):
        parts.append("--quick")
    parts += [f"--plan-resolution {c['plan_resolution']:g}",
              f"--validate-resolution {c['validate_resolution']:g}",
              f"--checker {c.get('checker', 'fcl')}",
              f"--sampler-backend {c.get('sampler', 'torchscript')}"]
    return " ".join(parts)


#: How the results header names each EvalConfig.sampler setting.
_SAMPLER_TEXT = {
    "auto": "auto (the core's native engine where a model's .simpnet file exists, else the "
            "TorchScript file called back in Python; each run records its backend)",
    "native": "native (the core's float32 engine on each model's .simpnet file)",
    "torchscript": "torchscript (each model's TorchScript file called back in Python)",
}


def write_results_doc(run_dirs: Sequence[str | os.PathLike], path: str | os.PathLike = "docs/results.md",
                      *, command: str | Sequence[str] | None = None, title: str = "Results") -> Path:
    """Write the results document (``docs/results.md``) from evaluated run folders.

    ``run_dirs``: folders written by ``run_eval`` (their ``results.json`` is read; run
    ``write_report`` first if missing). ``command``: the exact command(s) that produced them
    (default: reconstructed from each run's settings). The document holds, per run, the
    machine, the protocol and the decisions it rests on, Tables I-III with the paper's figures,
    SIMPNet's planning time against the paper's (ratio), the notes (skipped planners) and links
    to the figures and the OMPL log.
    """
    path = Path(path)
    reports = [load_report(d) for d in run_dirs]
    commands = [command] if isinstance(command, str) else list(command or [])
    if not commands:
        commands = [default_command(r["config"]) for r in reports]
    # The commit the evaluation ran on (recorded before it wrote its results), else today's.
    commit = reports[0]["config"].get("commit") or git_commit(short=True)
    out = [f"# {title}", "",
           "Produced by (from the repository root, with the shipped models in `models/`):", "", "```"]
    out += commands + ["```", ""]
    first = reports[0]["config"]
    c = first["config"]
    samplers = {r["config"]["config"].get("sampler", "torchscript") for r in reports}
    out += [f"Commit {commit or 'unknown'}; machine: {first.get('cpu', '?')}, {first.get('cpu_count')} "
            f"cores, {first.get('workers')} worker processes (one plan per core at a time); "
            f"{first.get('platform', '')}; collision backend: {c.get('checker', 'fcl')} (every "
            f"planner and the re-check); sampler backend of the neural planners: "
            f"{_SAMPLER_TEXT.get(c.get('sampler', 'torchscript'), c.get('sampler')) if len(samplers) == 1 else 'per section below'}.", "",
            "## Protocol and decisions", "",
            "- Problems: the saved suites in `suites/` (JSON; `simpnet.eval.make_suites` rebuilds them "
            "byte for byte). Every planner plans the identical queries with the identical collision checker. "
            "Every hard query of a suite is solvable: one that OMPL's RRTConnect, seeded by the query, "
            f"does not solve in {SOLVABLE_RULE.max_iterations:,} iterations (solvable queries needed at most 5,319) is replaced by "
            "the next one drawn (`simpnet.eval.suites.SolvableRule`; before it, the extended suite's "
            "seed-9 workspaces held 139 queries with one end out of the other's reach).",
            f"- Resolution: every planner plans at {c['plan_resolution']:g} rad (classical and neural "
            f"`resolution`; the neural replanning resolutions are SPEC's scaled by "
            f"{c['plan_resolution']:g}/0.05). Every returned path is re-checked by the evaluator at "
            f"{c['validate_resolution']:g} rad and counts as a success only if it passes; the "
            "\"Fine fails\" column counts the paths that failed only this re-check. Why: SPEC's default "
            "0.05 rad lets paths cut corners of obstacles. Measured on the paper suite's complex-unseen "
            "queries with Bi-RRT (1 s): planned at 0.05 rad, 18 of 200 paths fail a 0.01 rad re-check "
            "and 20 fail at 0.002; planned at 0.01 rad, 6 of 200 fail at 0.002 and no more at 0.001 "
            "(so 0.002 is as strict as a finer check), at about 4x the planning time (54 vs 12 ms "
            "mean). Both are options: `--plan-resolution`, `--validate-resolution`. The variants "
            "beyond the paper (SIMPNet hybrid, anytime and anytime hybrid) hold their own paths to the re-check's "
            f"resolution (`verify_resolution` {c['validate_resolution']:g}: planned at "
            f"{c['plan_resolution']:g}, then re-checked; the hybrid replans a failing segment with "
            "RRTConnect at the fine resolution, anytime restarts); the paper-mode variants and the "
            "classical planners return what they planned, as the paper's did. The paper-mode hybrid "
            "ends, where its segment repairs fail, with one RRTConnect call on the whole query in "
            "the time left; a path RRTConnect helped build (some segment it joined) is shortened "
            "as a whole by OMPL's simplifier (`simplify_fallback`, the library's default; before "
            "d27611d such paths were returned as joined, and the hybrid's median cost over Bi-RRT's "
            "on the hard complex-unseen queries was 0.947 at 15f5182). Every neural variant draws the "
            "paper's one proposal per network call and shortens by the lazy contraction alone, but the "
            "anytime hybrid (library defaults), which is "
            f"`simpnet.plan(..., anytime=True, fallback=True, fallback_after={ANYTIME_HYBRID_WAIT:g})` as a user "
            f"runs it: {DEFAULT_PROPOSALS} proposals per call, up to {DEFAULT_REPLAN_ATTEMPTS} replanning rounds per episode, "
            f"the network's restarts alone for the first {ANYTIME_HYBRID_WAIT:g} s, "
            "then RRTConnect joining what the network cannot, and corner cutting "
            f"(`corner_cuts` {DEFAULT_CORNER_CUTS}: each interior state v, between a and b, replaced by "
            "v + t (a - v) and v + t (b - v) for the largest t of "
            f"{', '.join(f'1/{2 ** i}' for i in range(1, DEFAULT_CORNER_CUTS + 1))} whose segment the robot's collision-sphere "
            "cover itself clears (`check_motion_conservative`: no exact confirmation, so no cut grazes an "
            "obstacle); the cut path checked at both resolutions), then shortcutting "
            f"(`shortcut_rounds` {DEFAULT_SHORTCUT_ROUNDS}: OMPL's shortcutPath, reduceVertices and "
            "collapseCloseVertices, every edit clear of the sphere cover at both resolutions, the rest of "
            "the path re-checked at both). The other neural variants replan "
            "up to SPEC's 5 rounds (`replan_attempts`), but SIMPNet "
            f"({MPNET_REPLAN_ROUNDS} rounds), the same planner with MPNet's replanning budget (its public "
            f"code's `MAX_NEURAL_REPLAN = {MPNET_REPLAN_ROUNDS}`; rounds past the fifth at SPEC's last "
            "resolution): how much of the drop with the obstacle count is the round budget; and SIMPNet (checked steps), the paper mode "
            "whose search drops a proposal whose segment from its chain's head collides (`checked_steps`), where the paper's lazy search keeps it for the rounds: how much is the lazy search.",
            f"- Budget rule (the paper's): in each environment Bi-RRT and IRRT* get SIMPNet's mean "
            f"planning time there as their time limit; the \"({c['fixed_budget']:g} s)\" rows give them a "
            f"fixed budget instead (Bi-RRT's also with {REFERENCE_SEEDS - 1} more seeds, `{COST_REFERENCE}-seed2` ..., "
            f"outside the tables: the cost reference). Neural planners are capped at {c['neural_time_limit']:g} s per query. "
            "Bi-RRT stops at its first solution; IRRT* spends its whole budget (then one "
            "simplification round, so its T can exceed the limit slightly).",
            "- T is the planner's own wall clock (`PlanResult.planning_time`) of every run, failures "
            "included; C is the cost of the solved paths (SPEC 5.6: the sum of the unwrapped "
            "joint-space L2 segment lengths, the segments the checker interpolated); std is the "
            "sample std (ddof = 1). All: each environment's uniform sample of queries. Hard: "
            "queries whose direct start-goal segment collides (at 0.01 rad), the sample's and "
            "those drawn after it until there are at least 100 per environment.",
            f"- Seeds: each plan's seed is a hash of (seed {c['seed']}, suite, environment, query, "
            "planner), so results do not depend on scheduling. The paper's figures were measured in "
            "Python with ROS/MoveIt on an i7-1355U laptop; ours in C++ (OMPL 1.5, FCL, samplers on "
            "CPU), so the time ratio compares implementations as much as machines.", ""]
    for rep in reports:
        cfg = rep["config"]
        suite = cfg["fingerprint"]["suite"] + (" (quick)" if cfg.get("quick") else "")
        invocations = cfg.get("invocations", [])
        seconds = sum(i["seconds"] for i in invocations) or cfg.get("last_run_seconds", 0)
        resumed = (f" over {len(invocations)} invocations (each later one planned again only the runs whose "
                   "model file, by sha256, or time limit had changed, and reused the rest)"
                   if len(invocations) > 1 else "")
        sampler = cfg["config"].get("sampler", "torchscript")
        heading = f"## Suite {suite}" + (f", sampler backend {sampler}" if len(reports) > 1 else "")
        out += [heading, "",
                f"{rep['runs']} runs at commit {cfg.get('commit') or 'unknown'}, {seconds / 60:.1f} min of "
                f"wall time on this machine{resumed} "
                f"({len(cfg['environments'])} environments, variants: {', '.join(cfg['variants'])}; "
                f"sampler backend of the neural planners: {_SAMPLER_TEXT.get(sampler, sampler)}).", ""]
        ratio = rep.get("wall_over_cpu")
        if ratio is not None:
            out += [f"Planning wall time / CPU time of the planning processes, over all runs: {ratio:.2f} "
                    f"({'no measurable CPU contention' if ratio < 1.15 else 'CPU contention: times are inflated'}"
                    ").", ""]
        if cfg.get("notes"):
            out += ["Notes:", ""] + [f"- {n}" for n in cfg["notes"]] + [""]
        out += _simpnet_ratio(rep)
        run_dir = None
        for d in run_dirs:
            if load_report(d)["config"]["fingerprint"] == cfg["fingerprint"]:
                run_dir = Path(d)
                break
        for key in ("table1", "table2", "table3"):
            if key in rep["files"] and run_dir is not None:
                text = (run_dir / rep["files"][key]).read_text(encoding="utf-8")
                out += [text.replace("## ", "### ", 1).replace("\n### ", "\n#### "), ""]
        if run_dir is not None:
            rel = Path(os.path.relpath(run_dir, path.parent))
            # runs.jsonl is not linked: it is large and not kept in the repository (.gitignore).
            out += [f"Files: `{rel / RUNS_FILE}` (every run, written by the command above), [OMPL benchmark log]"
                    f"({rel / rep['files'].get('ompl_log', '')}) (`ompl_benchmark_statistics "
                    f"{rep['files'].get('ompl_log', '')} -d benchmark.db`, then Planner Arena), "
                    f"[CSV tables]({rel}).", ""]
            figs = ("time_vs_success_all.png", "time_vs_success_hard.png", "cost.png", "success_vs_obstacles.png")
            out += [f"![{f[:-4]}]({rel / 'figures' / f})" for f in figs if (run_dir / "figures" / f).is_file()] + [""]
    atomic_write_text(path, "\n".join(out) + "\n")
    return path


def _simpnet_ratio(rep: dict[str, Any]) -> list[str]:
    lines = []
    for env in rep["config"]["environments"]:
        stats = rep["summary"].get(env["name"], {}).get(PAPER_PLANNER, {}).get("all")
        paper = paper_figure(PAPER_PLANNER, env["name"])
        if stats and paper and stats["T_mean"] is not None:
            lines.append(f"| {env['name']} | {_time(stats['T_mean'])} | {_num(paper.T)} | "
                         f"{stats['T_mean'] / paper.T:.3f} | {_num(stats['S'], 1)} | {_num(paper.S, 0)} |")
    if not lines:
        return []
    return ["SIMPNet's planning time against the paper's:", "",
            "| Environment | Our T (s) | Paper T (s) | Ratio | Our S (%) | Paper S (%) |",
            "|---|---|---|---|---|---|", *lines, ""]
