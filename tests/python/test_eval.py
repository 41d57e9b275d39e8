"""The evaluation (simpnet.eval): saved suites, the quick protocol run end to end with classical
planners and a tiny TorchScript sampler, resume, seeding independent of scheduling, the budget
rule, tables, figures, the results document and the OMPL log read by OMPL's own script."""

from __future__ import annotations

import json
import shutil
import sqlite3
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

import simpnet
from simpnet import eval as ev
from simpnet.eval import paper, suites, variants
from simpnet.eval.records import current_runs

REPO = Path(__file__).resolve().parents[2]
OMPL_STATS = shutil.which("ompl_benchmark_statistics") or "/usr/bin/ompl_benchmark_statistics"


# ------------------------------------------------------------------ fixtures

@pytest.fixture(scope="module")
def paper_suite():
    return ev.load_suite(REPO / "suites" / "paper.json")


@pytest.fixture(scope="module")
def tiny_suite(paper_suite, tmp_path_factory):
    """Three queries of simple-seen and of complex-unseen (where Bi-RRT has real work)."""
    sub = paper_suite.subset(3)
    suite = ev.Suite("tiny", "test", [sub.environment("simple-seen"), sub.environment("complex-unseen")])
    return suite.save(tmp_path_factory.mktemp("suite") / "tiny.json")


@pytest.fixture(scope="module")
def models_dir(tmp_path_factory):
    """simpnet-simple.pt and simpnet-complex.pt: half way to the target plus noise (TorchScript);
    no mpnet model, so mpnet must be skipped with a note."""
    torch = pytest.importorskip("torch")
    from simpnet import neural

    class NoisyStep(torch.nn.Module):
        def forward(self, node_features: torch.Tensor, q: torch.Tensor, q_target: torch.Tensor,
                    obstacles: torch.Tensor, obstacle_mask: torch.Tensor) -> torch.Tensor:
            return q + 0.5 * (q_target - q) + 0.3 * torch.randn_like(q)

    out = tmp_path_factory.mktemp("models")
    meta = neural.SamplerMetadata(planner="simpnet", feature_kind="full", dof=6, robot="ur5e")
    for family in ("simple", "complex"):
        neural.save_sampler(NoisyStep(), out / f"simpnet-{family}.pt", meta)
    return out


QUICK_CONFIG = ev.EvalConfig(neural_time_limit=0.5, fixed_budget=0.2)


@pytest.fixture(scope="module")
def quick_run(models_dir, tmp_path_factory):
    """The quick paper protocol (5 queries per environment) on 2 worker processes."""
    out = tmp_path_factory.mktemp("results")
    t0 = time.perf_counter()
    run_dir = ev.run_eval("paper", quick=True, planners=["simpnet", "mpnet", "rrt-connect",
                                                         "informed-rrt-star"],
                          out_dir=out, workers=2, models_dir=models_dir, progress=False,
                          config=QUICK_CONFIG, suites_dir=REPO / "suites")
    return run_dir, time.perf_counter() - t0


# ------------------------------------------------------------------ suites

def test_saved_suites_are_what_make_suites_writes(tmp_path):
    # paper and obstacles rebuilt whole; extended (minutes to sample) by two of its environments
    written = ev.make_suites(tmp_path, names=("paper", "obstacles"))
    assert [p.name for p in written] == ["paper.json", "obstacles.json"]
    for path in written:
        assert path.read_bytes() == (REPO / "suites" / path.name).read_bytes(), path.name
    extended = ev.load_suite(REPO / "suites" / "extended.json")
    robot = simpnet.Robot.ur5e()
    for family, seed in (("simple", 1003), ("complex", 9)):  # complex seed 9: the rule drops queries
        env = suites.extended_environment(robot, family, seed)
        assert env.to_dict() == extended.environment(env.name).to_dict()


def test_every_environment_has_at_least_100_hard_queries_beside_its_sample():
    old_paper_prefix = {"simple-seen": 17, "simple-unseen": 7, "complex-seen": 142, "complex-unseen": 139}
    for name in ("paper", "obstacles", "extended"):
        suite = ev.load_suite(REPO / "suites" / f"{name}.json")
        for env in suite.environments:
            qs = env.query_set
            assert int(qs.hard.sum()) >= suites.MIN_HARD, env.name
            n_all = int(qs.in_all.sum())
            assert n_all == (50 if name == "extended" else 200)
            assert qs.hard[n_all:].all()  # only hard queries are added after the sample
            if name == "paper" and env.name in old_paper_prefix:  # the sample itself is unchanged
                assert int(qs.hard[:n_all].sum()) == old_paper_prefix[env.name]
    simple = ev.load_suite(REPO / "suites" / "paper.json").environment("simple-unseen").query_set
    assert len(simple) == 200 + 93 and simple.n_all == 200


def test_sample_with_hard_is_the_sample_then_hard_queries_and_has_a_cap(table_scene):
    robot = simpnet.Robot.ur5e()
    scene = simpnet.workspaces.generate("simple", 3)
    checker = simpnet.CollisionChecker(robot, scene)
    queries, hard, n_all = simpnet.workspaces.sample_with_hard(robot, scene, 10, 6, seed=2, checker=checker,
                                                               resolution=0.01)
    assert n_all == 10 and hard.sum() == max(6, hard[:10].sum()) and hard[10:].all()
    np.testing.assert_array_equal(queries[:10], simpnet.workspaces.sample_queries(robot, scene, 10, 2))
    np.testing.assert_array_equal(hard, simpnet.workspaces.hard_mask(checker, queries, 0.01))
    stream = simpnet.workspaces.sample_queries(robot, scene, 200, 2)  # the extras come from the same stream
    extras = [i for i in range(10, 200) if any(np.array_equal(stream[i], q) for q in queries[10:])]
    assert len(extras) == len(queries) - 10
    with pytest.raises(RuntimeError, match="min_hard=50 .*max_queries=20"):
        simpnet.workspaces.sample_with_hard(robot, scene, 10, 50, seed=2, checker=checker, max_queries=20)
    with pytest.raises(ValueError, match="min_hard"):
        simpnet.workspaces.sample_with_hard(robot, scene, 10, -1, seed=2)
    with pytest.raises(ValueError, match="sample_options"):
        simpnet.workspaces.sample_with_hard(robot, scene, 10, 1, seed=2, bogus=1)


def test_sample_with_hard_replaces_the_hard_queries_accept_rejects():
    robot = simpnet.Robot.ur5e()
    scene = simpnet.workspaces.generate("simple", 3)
    checker = simpnet.CollisionChecker(robot, scene)
    stream = simpnet.workspaces.sample_queries(robot, scene, 1000, 2)
    stream_hard = simpnet.workspaces.hard_mask(checker, stream, 0.01)
    asked = []

    def accept(start, goal):  # a rule that rejects the hard queries starting with shoulder_pan > 0
        asked.append(start)
        return bool(start[0] <= 0)

    queries, hard, n_all = simpnet.workspaces.sample_with_hard(robot, scene, 10, 6, seed=2, checker=checker,
                                                               resolution=0.01, accept=accept)
    kept = [i for i in range(1000) if not stream_hard[i] or stream[i][0][0] <= 0]
    # the uniform sample: the stream's first 10 accepted queries; then accepted hard ones only
    assert n_all == 10 and len(queries) >= 10
    np.testing.assert_array_equal(queries[:10], stream[kept[:10]])
    assert hard[10:].all() and hard.sum() >= 6
    assert all(q[0][0] <= 0 for q, h in zip(queries, hard) if h)
    assert any(stream_hard[i] and stream[i][0][0] > 0 for i in range(kept[9]))  # something was rejected
    # only hard queries are asked about (an easy one's direct segment solves it)
    hard_starts = [stream[i][0] for i in range(1000) if stream_hard[i]]
    assert asked and all(any(np.array_equal(a, h) for h in hard_starts) for a in asked)
    assert len(asked) > hard.sum()  # the rejected ones were asked too
    with pytest.raises(RuntimeError, match="of the n=10 accepted queries .*max_queries=10"):
        simpnet.workspaces.sample_with_hard(robot, scene, 10, 0, seed=2, checker=checker, resolution=0.01,
                                            max_queries=10, accept=lambda start, goal: False)


# One query of workspace simple seed 9 (the extended suite's before the rule): RRTConnect joins its
# start, not its goal (shoulder_pan 2.34 rad), to a state of a solvable query; and a solvable hard
# query of the same workspace.
_TRAPPED = ([-0.2199748720018162, -1.4958422261608106, -1.8211603502535492, 2.9481010084343087,
             1.019704986423318, -2.690169466512006],
            [2.34409205799959, -1.6868282506107306, 0.9200677723479691, -0.4161470924383348,
             1.9356461852032494, -2.493001424517689])
_SOLVABLE = ([-0.837297830998871, -2.2072265668495348, -0.32356370337152107, -2.0810862055114185,
              -1.604965526238689, 0.21588664920436917],
             [-0.04976207778801678, -2.8437992631638607, 0.30408279867095045, 3.0108052801902945,
              -2.4798694943651967, -0.616779267663599])


def test_solvable_rule_drops_a_query_with_an_end_out_of_reach():
    robot = simpnet.Robot.ur5e()
    checker = simpnet.CollisionChecker(robot, simpnet.workspaces.generate("simple", 9))
    rule = suites.SOLVABLE_RULE
    trapped = tuple(np.asarray(q) for q in _TRAPPED)
    solvable = tuple(np.asarray(q) for q in _SOLVABLE)
    assert simpnet.workspaces.is_hard(checker, *trapped, 0.01) and simpnet.workspaces.is_hard(checker, *solvable, 0.01)
    assert not rule.solves(checker, *trapped)
    assert rule.solves(checker, *solvable)
    assert rule.seed(*solvable) == rule.seed(*solvable) != rule.seed(*trapped)
    # nor does RRT* (2 s)
    assert not simpnet.plan(*trapped, checker, planner="rrt-star", time_limit=2.0, seed=1).success
    suite = ev.load_suite(REPO / "suites" / "extended.json")
    assert suite.meta["solvable"] == rule.to_dict()
    qs = suite.environment("simple-seen-s9").query_set
    assert qs.meta["unsolvable_dropped"] > 0
    assert not any(np.array_equal(q, np.asarray(_TRAPPED)) for q in qs.queries)


def test_toy_suites_are_configurable():
    toy = suites.build_suite("paper", n_queries=4, min_hard=3)
    for env in toy.environments:
        assert int(env.query_set.in_all.sum()) == 4 and env.query_set.hard.sum() >= 3
    assert toy.meta["min_hard"] == 3
    again = ev.Suite.from_dict(json.loads(toy.to_json()))
    assert [e.query_set.n_all for e in again.environments] == [e.query_set.n_all for e in toy.environments]
    bad = json.loads(toy.to_json())
    qs = next(e["query_set"] for e in bad["environments"] if e["query_set"].get("n_all") is not None)
    qs["hard"][-1] = False
    with pytest.raises(ValueError, match="n_all"):
        ev.Suite.from_dict(bad)


def test_paper_suite_follows_the_protocol(paper_suite):
    table1 = [e for e in paper_suite.environments if "I" in e.tables]
    assert [e.name for e in table1] == list(paper.PAPER_ENVIRONMENTS)
    assert all(int(e.query_set.in_all.sum()) == 200 and e.planners is None for e in table1)
    assert [e.seen for e in table1] == [True, False, True, False]
    assert [e.family for e in table1] == ["simple", "simple", "complex", "complex"]
    assert paper_suite.environment("simple-unseen").query_set.meta == {"layout": "paper_unseen", "unsolvable_dropped": 0}
    table3 = sorted((e for e in paper_suite.environments if "III" in e.tables), key=lambda e: e.n_objects)
    assert [e.n_objects for e in table3] == [4, 5, 6, 7]
    assert all(e.model_family == "complex" and int(e.query_set.in_all.sum()) == 200 for e in table3)
    # hard flags are what the checker says at the suite's resolution
    env = paper_suite.environment("complex-seen")
    checker = simpnet.CollisionChecker(simpnet.Robot.ur5e(), env.query_set.scene)
    q = env.query_set.queries[:20]
    np.testing.assert_array_equal(env.query_set.hard[:20],
                                  simpnet.workspaces.hard_mask(checker, q, suites.HARD_RESOLUTION))


def test_obstacles_and_extended_suites(paper_suite):
    obstacles = ev.load_suite(REPO / "suites" / "obstacles.json")
    assert [e.n_objects for e in obstacles.environments] == [4, 5, 6, 7]
    seven = obstacles.environment("complex-unseen-7obs").query_set
    np.testing.assert_array_equal(seven.queries, paper_suite.environment("complex-unseen").query_set.queries)
    extended = ev.load_suite(REPO / "suites" / "extended.json")
    assert len(extended.environments) == 40
    assert sum(int(e.query_set.in_all.sum()) for e in extended.environments) == 2000
    assert sum(e.seen for e in extended.environments) == 20


def test_suite_lookup_and_misuse(tmp_path, paper_suite):
    assert ev.load_suite("paper", REPO / "suites").digest() == paper_suite.digest()
    with pytest.raises(ValueError, match="suite"):
        ev.load_suite("nonsense")
    with pytest.raises(FileNotFoundError, match="suite"):
        ev.load_suite(tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ValueError, match="suite"):
        ev.load_suite(tmp_path / "bad.json")
    sub = paper_suite.subset(2)
    assert all(len(e) == 2 for e in sub.environments)
    np.testing.assert_array_equal(sub.environments[0].query_set.queries,
                                  paper_suite.environments[0].query_set.queries[:2])


def test_misuse_raises(tiny_suite, tmp_path):
    with pytest.raises(ValueError, match="planners"):
        ev.run_eval(tiny_suite, planners=["bogus"], out_dir=tmp_path, progress=False)
    with pytest.raises(ValueError, match="workers"):
        ev.run_eval(tiny_suite, workers=-1, out_dir=tmp_path, progress=False)
    with pytest.raises(ValueError, match="plan_resolution"):
        ev.EvalConfig(plan_resolution=0)
    with pytest.raises(ValueError, match="config"):
        ev.run_eval(tiny_suite, config={"seed": 1}, out_dir=tmp_path, progress=False)


def test_paper_figures():
    assert paper.paper_figure("simpnet", "complex-seen") == (7.4, 6.3, 72)
    assert paper.paper_figure("simpnet-relaxedfk", "complex-unseen").S == 54
    assert paper.paper_figure("simpnet-hybrid", "simple-seen") is None
    assert paper.PAPER_TABLE3_S == {4: 90, 5: 70, 6: 62, 7: 55}


# ------------------------------------------------------------------ the quick protocol

def test_quick_run_finishes_fast_and_writes_everything(quick_run):
    run_dir, seconds = quick_run
    assert run_dir.name == "paper-quick"
    for name in ("runs.jsonl", "config.json", "results.json", "tables.md", "table1.md", "table1.csv",
                 "table2.md", "table2.csv", "table3.md", "table3.csv", "paper.ompl.log",
                 "figures/time_vs_success_all.png", "figures/time_vs_success_hard.png",
                 "figures/cost.png", "figures/success_vs_obstacles.png", "ompl/complex-unseen.log"):
        assert (run_dir / name).is_file(), name
    runs = current_runs(run_dir)
    by_variant = {}
    for r in runs:
        by_variant.setdefault(r["variant"], []).append(r)
    # SIMPNet runs in all 7 environments (Table III's three too), the classical ones in Table I's 4
    assert len(by_variant["simpnet"]) == 7 * 5
    assert len(by_variant["rrt-connect"]) == len(by_variant["informed-rrt-star"]) == 4 * 5
    assert "mpnet" not in by_variant
    config = json.loads((run_dir / "config.json").read_text())
    assert any("mpnet" in n and "skipped" in n for n in config["notes"])
    assert "skipped: no mpnet-simple.pt model" in (run_dir / "table1.md").read_text()


def test_quick_run_records_are_honest(quick_run):
    run_dir, _ = quick_run
    runs = current_runs(run_dir)
    suite = ev.load_suite(REPO / "suites" / "paper.json").subset(5)
    robot = simpnet.Robot.ur5e()
    checkers = {}
    for r in runs:
        env = suite.environment(r["environment"])
        q = env.query_set.queries[r["query"]]
        assert r["hard"] == bool(env.query_set.hard[r["query"]])
        assert r["solved"] == bool(r["planner_success"] and r["valid"])
        if r["solved"]:
            checker = checkers.setdefault(env.name, simpnet.CollisionChecker(robot, env.query_set.scene))
            path = np.array(r["path"])
            np.testing.assert_allclose(path[0], q[0], atol=1e-6)
            np.testing.assert_allclose(path[-1], q[1], atol=1e-6)
            assert checker.check_path(path, QUICK_CONFIG.validate_resolution)
            assert r["cost"] == pytest.approx(simpnet.path_cost(path))
        assert r["status"] != "error", r.get("error")


def test_budget_rule_gives_classical_planners_simpnets_mean_time(quick_run):
    run_dir, _ = quick_run
    runs = current_runs(run_dir)
    for env in paper.PAPER_ENVIRONMENTS:
        simp = [r["planning_time"] for r in runs if r["environment"] == env and r["variant"] == "simpnet"]
        expected = max(QUICK_CONFIG.min_budget, float(np.mean(simp)))
        for variant in ("rrt-connect", "informed-rrt-star"):
            limits = [r["time_limit"] for r in runs if r["environment"] == env and r["variant"] == variant]
            assert len(limits) == 5 and limits == pytest.approx([expected] * 5)


def test_tables_and_results_json(quick_run):
    run_dir, _ = quick_run
    results = ev.load_report(run_dir)
    s = results["summary"]["complex-unseen"]["rrt-connect"]["all"]
    assert s["n"] == 5 and 0 <= s["S"] <= 100 and s["T_median"] is not None
    assert results["summary"]["complex-unseen"]["simpnet"]["hard"]["n"] == sum(
        1 for r in current_runs(run_dir) if r["environment"] == "complex-unseen"
        and r["variant"] == "simpnet" and r["hard"])
    table1 = (run_dir / "table1.csv").read_text().splitlines()
    assert table1[0].startswith("subset,environment,variant")
    assert len(table1) == 1 + 2 * 4 * 4  # subsets x environments x variants (mpnet rows say skipped)
    t3 = (run_dir / "table3.md").read_text()
    assert "| 4 | complex-unseen-4obs |" in t3 and "| 7 | complex-unseen |" in t3
    assert "Paper T" in (run_dir / "table1.md").read_text()


def test_resume_skips_done_runs_and_adds_new_variants(quick_run, models_dir, tmp_path):
    run_dir, _ = quick_run
    copy = tmp_path / "paper-quick"
    shutil.copytree(run_dir, copy)
    before = len((copy / "runs.jsonl").read_text().splitlines())
    kwargs = dict(quick=True, out_dir=tmp_path, workers=0, models_dir=models_dir, progress=False,
                  config=QUICK_CONFIG, suites_dir=REPO / "suites", report=False)
    ev.run_eval("paper", planners=["simpnet", "rrt-connect", "informed-rrt-star"], **kwargs)
    assert len((copy / "runs.jsonl").read_text().splitlines()) == before
    ev.run_eval("paper", planners=["simpnet", "rrt-connect-1s"], **kwargs)
    lines = (copy / "runs.jsonl").read_text().splitlines()
    assert len(lines) == before + 4 * 5
    # SIMPNet's stored times still set the budget rule when only a classical planner is asked for
    ev.run_eval("paper", planners=["rrt-connect"], **kwargs)
    assert len((copy / "runs.jsonl").read_text().splitlines()) == len(lines)
    header = json.loads((copy / "config.json").read_text())
    assert header["budget_fallback"] == []
    # the folder's report still covers every variant it holds
    assert header["variants"] == ["simpnet", "mpnet", "rrt-connect", "informed-rrt-star", "rrt-connect-1s"]
    assert len(header["invocations"]) == 4
    with pytest.raises(ValueError, match="other settings"):
        ev.run_eval("paper", planners=["rrt-connect"], **{**kwargs, "config": ev.EvalConfig(seed=7)})


def test_resume_reruns_a_variant_whose_options_changed(tiny_suite, tmp_path, monkeypatch):
    import dataclasses

    kwargs = dict(planners=["rrt-connect-1s"], out_dir=tmp_path, workers=0, progress=False, report=False,
                  config=ev.EvalConfig(fixed_budget=0.3))
    run_dir = ev.run_eval(tiny_suite, **kwargs)
    runs = run_dir / "runs.jsonl"
    first = len(runs.read_text().splitlines())
    assert first == 6 and len({json.loads(line)["options_sha"] for line in runs.read_text().splitlines()}) == 1
    ev.run_eval(tiny_suite, **kwargs)
    assert len(runs.read_text().splitlines()) == first  # same options: reused
    # The variant's definition changes (a new release, say): its stored runs no longer count.
    v = ev.VARIANTS["rrt-connect-1s"]
    monkeypatch.setitem(ev.VARIANTS, "rrt-connect-1s", dataclasses.replace(v, options=(("range", 1.0),)))
    ev.run_eval(tiny_suite, **kwargs)
    records = [json.loads(line) for line in runs.read_text().splitlines()]
    assert len(records) == 2 * first
    assert len({r["options_sha"] for r in records}) == 2
    # Records written before the digest was recorded run again too.
    old = [{k: x for k, x in r.items() if k != "options_sha"} for r in records]
    runs.write_text("".join(json.dumps(r) + "\n" for r in old))
    ev.run_eval(tiny_suite, **kwargs)
    assert len(runs.read_text().splitlines()) == 3 * first


def test_interrupted_file_resumes(tiny_suite, tmp_path):
    kwargs = dict(planners=["rrt-connect-1s"], out_dir=tmp_path, workers=0, progress=False,
                  config=ev.EvalConfig(fixed_budget=0.3))
    run_dir = ev.run_eval(tiny_suite, **kwargs)
    lines = (run_dir / "runs.jsonl").read_text().splitlines()
    assert len(lines) == 6
    # drop two runs and tear the last line, as a killed run leaves it
    (run_dir / "runs.jsonl").write_text("\n".join(lines[:3]) + "\n" + lines[3][:40])
    ev.run_eval(tiny_suite, **kwargs)
    runs = current_runs(run_dir)
    assert sorted((r["environment"], r["query"]) for r in runs) == sorted(
        (e, q) for e in ("simple-seen", "complex-unseen") for q in range(3))


def test_the_commit_is_read_before_a_fresh_run_removes_the_old_runs(tiny_suite, tmp_path, monkeypatch):
    """resume=False removes runs.jsonl, which may be a tracked file: the header's commit must be
    read before, or a clean checkout would be recorded as "+dirty"."""
    from simpnet.eval import runner

    kwargs = dict(planners=["rrt-connect-1s"], out_dir=tmp_path, workers=0, progress=False,
                  config=ev.EvalConfig(fixed_budget=0.3), report=False)
    run_dir = ev.run_eval(tiny_suite, **kwargs)
    seen = []
    monkeypatch.setattr(runner, "git_commit",
                        lambda short=False: seen.append((run_dir / "runs.jsonl").is_file()) or "abc1234")
    ev.run_eval(tiny_suite, resume=False, **kwargs)
    assert seen == [True]
    assert json.loads((run_dir / "config.json").read_text())["commit"] == "abc1234"


def test_seeds_do_not_depend_on_scheduling(tiny_suite, tmp_path):
    kwargs = dict(planners=["rrt-connect-1s"], progress=False, config=ev.EvalConfig(fixed_budget=5.0),
                  report=False)
    serial = current_runs(ev.run_eval(tiny_suite, out_dir=tmp_path / "a", workers=0, **kwargs))
    pooled = current_runs(ev.run_eval(tiny_suite, out_dir=tmp_path / "b", workers=2, **kwargs))
    key = lambda r: (r["environment"], r["query"])  # noqa: E731
    for a, b in zip(sorted(serial, key=key), sorted(pooled, key=key)):
        assert a["seed"] == b["seed"]
        assert a["status"] == b["status"] == "solved"
        np.testing.assert_array_equal(np.array(a["path"]), np.array(b["path"]))


def test_budget_rule_without_simpnet_falls_back_with_a_note(tiny_suite, tmp_path):
    run_dir = ev.run_eval(tiny_suite, planners=["rrt-connect"], out_dir=tmp_path, workers=0,
                          progress=False, config=ev.EvalConfig(fixed_budget=0.25))
    assert {r["time_limit"] for r in current_runs(run_dir)} == {0.25}
    config = json.loads((run_dir / "config.json").read_text())
    assert config["budget_fallback"] == ["simple-seen", "complex-unseen"]
    assert "no SIMPNet T" in (run_dir / "table1.md").read_text()


# ------------------------------------------------------------------ OMPL log and the results document

@pytest.mark.skipif(not Path(OMPL_STATS).is_file(), reason="OMPL's ompl_benchmark_statistics is not installed")
def test_ompl_log_parses_with_ompls_script(quick_run, tmp_path):
    run_dir, _ = quick_run
    db = tmp_path / "bench.db"
    proc = subprocess.run([OMPL_STATS, str(run_dir / "paper.ompl.log"), "-d", str(db)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    con = sqlite3.connect(db)
    try:
        planners = dict(con.execute("SELECT name, COUNT(*) FROM plannerConfigs "
                                    "JOIN runs ON runs.plannerid = plannerConfigs.id GROUP BY name"))
        assert planners == {"simpnet": 35, "rrt-connect": 20, "informed-rrt-star": 20}
        solved = con.execute("SELECT SUM(solved) FROM runs").fetchone()[0]
        assert solved == sum(r["solved"] for r in current_runs(run_dir))
        cols = {row[1] for row in con.execute("PRAGMA table_info(runs)")}
        assert {"time", "solved", "status", "collision_checks", "solution_length", "hard"} <= cols
        statuses = dict(con.execute("SELECT value, description FROM enums WHERE name = 'status'"))
        assert statuses[6] == "Exact solution"
        envs = [row[0] for row in con.execute("SELECT description FROM enums WHERE name = 'environment' "
                                              "ORDER BY value")]
        assert envs[:4] == list(paper.PAPER_ENVIRONMENTS)
        assert con.execute("SELECT COUNT(*) FROM bestPlannerConfigs").fetchone()[0] == 3
    finally:
        con.close()
    per_env = subprocess.run([OMPL_STATS, str(run_dir / "ompl" / "simple-seen.log"), "-d",
                              str(tmp_path / "env.db")], capture_output=True, text=True, timeout=120)
    assert per_env.returncode == 0, per_env.stdout + per_env.stderr


def test_results_doc(quick_run, tmp_path):
    run_dir, _ = quick_run
    doc = ev.write_results_doc([run_dir], tmp_path / "docs" / "results.md",
                               command="simpnet eval --suite paper --quick")
    text = doc.read_text()
    assert "simpnet eval --suite paper --quick" in text
    assert "Table I" in text and "Table II" in text and "Table III" in text
    assert "SIMPNet's planning time against the paper's" in text
    assert "skipped" in text and "Protocol and decisions" in text
    assert "figures/time_vs_success_all.png" in text
    # rewriting the report from the folder alone gives the same summary
    again = ev.write_report(run_dir)
    assert again["summary"] == ev.load_report(run_dir)["summary"]


# ------------------------------------------------------------------ names from files (issue 17, item 1)

@pytest.mark.parametrize("name", ["/tmp/evil", "../../evil", "..", "a/b", "a\\b", "", "x\ny"])
def test_a_suite_name_that_is_no_file_name_is_refused(tiny_suite, tmp_path, name):
    """The suite's name becomes the run folder: a file naming it "/tmp/x" or "../../x" must not
    make the evaluation write outside --out."""
    data = json.loads(Path(tiny_suite).read_text())
    data["name"] = name
    path = tmp_path / "evil.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"data\['name'\]"):
        ev.load_suite(path)
    # A suite built in code is checked where its name becomes a path.
    suite = ev.load_suite(tiny_suite)
    suite.name = name
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=r"suite\['name'\]"):
        ev.run_eval(suite, planners=["rrt-connect-1s"], out_dir=out, workers=0, progress=False)
    assert not (tmp_path / "evil").exists() and not list(out.glob("**/runs.jsonl"))


@pytest.mark.parametrize("key, value", [("name", "../../evil"), ("name", ".."), ("model_family", "../../evil"),
                                        ("model_family", "/tmp/evil")])
def test_an_environment_or_model_family_that_is_no_file_name_is_refused(tiny_suite, tmp_path, key, value):
    """Environment names name the OMPL logs (ompl/<env>.log), model families the model files
    (<planner>-<family>.pt)."""
    data = json.loads(Path(tiny_suite).read_text())
    data["environments"][0][key] = value
    path = tmp_path / "evil.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=rf"\['environments'\]\[0\]\['{key}'\]"):
        ev.load_suite(path)


def test_a_report_refuses_a_config_whose_suite_name_leaves_the_folder(tiny_suite, tmp_path):
    run_dir = ev.run_eval(tiny_suite, planners=["rrt-connect-1s"], out_dir=tmp_path, workers=0,
                          progress=False, report=False, config=ev.EvalConfig(fixed_budget=0.3))
    header = json.loads((run_dir / "config.json").read_text())
    header["fingerprint"]["suite"] = "../../evil"
    (run_dir / "config.json").write_text(json.dumps(header))
    with pytest.raises(ValueError, match="fingerprint"):
        ev.write_report(run_dir)
    assert not list(tmp_path.parent.glob("evil*"))


def test_variants_come_from_the_registry():
    from simpnet.planners import NEURAL_PLANNERS, REGISTRY

    paper = {"proposals": 1, "corner_cuts": 0, "shortcut_rounds": 0, "encoder_dropout": True, "replan_attempts": 5}
    neural = [v for v in ev.VARIANTS.values() if v.neural and dict(v.options) == paper]
    assert [v.id for v in neural] == list(NEURAL_PLANNERS)
    # Every neural variant plans the paper's algorithm, one proposal per network call from the
    # paper's sampler (dropout in its obstacle encoder too), no corner cutting and no shortcutting, but
    # the anytime hybrid, which is simpnet.plan's with the library's defaults (4 proposals, the
    # encoder without dropout, 3 halvings of corner cutting, a round of shortcutting).
    assert all(dict(v.options)["proposals"] == 1 and dict(v.options)["corner_cuts"] == 0
               and dict(v.options)["shortcut_rounds"] == 0 and dict(v.options)["encoder_dropout"] is True
               for v in ev.VARIANTS.values() if v.neural and v.id != "simpnet-anytime-hybrid")
    # SPEC's 5 replanning rounds (the library's default is MPNet's 11), but the 11-round variant.
    assert all(dict(v.options)["replan_attempts"] == (11 if v.id == ev.ROUNDS_VARIANT else 5)
               for v in ev.VARIANTS.values() if v.neural and v.id != "simpnet-anytime-hybrid")
    assert dict(ev.VARIANTS["simpnet-anytime-hybrid"].options) == {"anytime": True, "fallback": True,
                                                                  "fallback_after": 0.05}
    for v in ev.VARIANTS.values():
        assert v.label.startswith(REGISTRY[v.planner].label)
    assert [v for v in ev.VARIANTS if v.endswith("-1s")] == ["rrt-connect-1s", "informed-rrt-star-1s"]
    assert dict(ev.VARIANTS["simpnet-hybrid"].options) == {"fallback": True, **paper}
    assert dict(ev.VARIANTS["simpnet-anytime"].options) == {"anytime": True, **paper}
    # Only the two variants beyond the paper hold their paths to the evaluator's re-check.
    assert [v.id for v in ev.VARIANTS.values() if v.verify] == ["simpnet-hybrid", "simpnet-anytime",
                                                                 "simpnet-anytime-hybrid"]
    # The paper's fixed rounds are the default; anytime mode runs when asked for.
    assert "simpnet-anytime" not in ev.DEFAULT_VARIANTS and "simpnet-anytime-hybrid" not in ev.DEFAULT_VARIANTS
    assert {"simpnet-anytime", "simpnet-anytime-hybrid"} <= set(variants.select_variants(None, quick=False, anytime=True))
    assert variants.select_variants(["simpnet"], quick=True, anytime=True) == ["simpnet", "simpnet-anytime",
                                                                                "simpnet-anytime-hybrid"]


def test_anytime_variant_plans_until_its_limit(tiny_suite, models_dir, tmp_path):
    run_dir = ev.run_eval(tiny_suite, planners=["simpnet"], anytime=True, out_dir=tmp_path, workers=0,
                          models_dir=models_dir, progress=False, report=False,
                          config=ev.EvalConfig(neural_time_limit=0.3))
    runs = current_runs(run_dir)
    paper_mode = [r for r in runs if r["variant"] == "simpnet"]
    anytime = [r for r in runs if r["variant"] == "simpnet-anytime"]
    hybrid = [r for r in runs if r["variant"] == "simpnet-anytime-hybrid"]
    assert len(paper_mode) == len(anytime) == len(hybrid) == 6
    assert all(r["stats"]["restarts"] == 0 for r in paper_mode)
    assert all(r["status"] in ("solved", "timeout") for r in anytime + hybrid)
    assert all(r["stats"]["restarts"] >= 1 for r in anytime if not r["stats"]["direct"])


def test_hybrid_and_anytime_jobs_verify_at_the_re_check_resolution(tiny_suite, models_dir, tmp_path):
    from simpnet.eval import runner

    config = ev.EvalConfig(validate_resolution=0.003)
    suite = ev.load_suite(tiny_suite)
    ids = ("simpnet", "simpnet-hybrid", "simpnet-anytime", "simpnet-anytime-hybrid", "rrt-connect-1s")
    evaluation = runner._Evaluation(suite, list(ids), config, tmp_path, quick=False, models_dir=models_dir,
                                    resume=False, workers=0)
    env = suite.environments[0]
    options = {vid: evaluation.jobs_for(env, vid, 5.0)[0][0].options for vid in ids}
    assert {options[v]["verify_resolution"] for v in ("simpnet-hybrid", "simpnet-anytime", "simpnet-anytime-hybrid")} == {0.003}
    # The anytime hybrid plans with the library's proposals per call, the others with the paper's one.
    assert "proposals" not in options["simpnet-anytime-hybrid"] and options["simpnet-anytime"]["proposals"] == 1
    assert "verify_resolution" not in options["simpnet"] and "verify_resolution" not in options["rrt-connect-1s"]
    assert all(o["resolution"] == config.plan_resolution for o in options.values())


def test_anytime_runs_where_simpnet_runs_and_table_iii_reports_both(paper_suite, models_dir, tmp_path):
    """An environment that lists only SIMPNet (Table III's) also runs its anytime variant."""
    sub = paper_suite.subset(3)
    four = sub.environment("complex-unseen-4obs")
    assert four.planners == ("simpnet",)
    suite = ev.Suite("tiny3", "test", [four]).save(tmp_path / "tiny3.json")
    run_dir = ev.run_eval(suite, planners=["simpnet", "rrt-connect-1s"], anytime=True, out_dir=tmp_path,
                          workers=0, models_dir=models_dir, progress=False,
                          config=ev.EvalConfig(neural_time_limit=0.3, fixed_budget=0.2))
    assert {r["variant"] for r in current_runs(run_dir)} == {"simpnet", "simpnet-anytime", "simpnet-anytime-hybrid"}
    table = (run_dir / "table3.md").read_text()
    assert "S all, anytime (%)" in table and "not run" not in table
    row = json.loads((run_dir / "results.json").read_text())["tables"]["table3"][0]
    assert 0 <= row["S_anytime"] <= 100 and row["n"] == 3


@pytest.mark.parametrize("variant, option, paper_value, value, heading, key", [
    (ev.ROUNDS_VARIANT, "replan_attempts", 5, 11, "11 rounds", "rounds"),
    (ev.CHECKED_VARIANT, "checked_steps", None, True, "checked steps", "checked")])
def test_simpnet_modes_are_the_paper_mode_with_one_option_changed(paper_suite, models_dir, tmp_path, variant, option,
                                                                  paper_value, value, heading, key):
    """SIMPNet (11 rounds: MPNet's replanning budget) and SIMPNet (checked steps) each differ from
    the paper mode by one option, run wherever SIMPNet does (Table III's environments list only
    SIMPNet) and get their own Table III columns."""
    from simpnet.eval import runner

    assert variant in (ev.ROUNDS_VARIANT, ev.CHECKED_VARIANT) and variant in ev.DEFAULT_VARIANTS
    assert ev.ROUNDS_VARIANT == "simpnet-11-rounds" and ev.CHECKED_VARIANT == "simpnet-checked-steps"
    sub = paper_suite.subset(3)
    four = sub.environment("complex-unseen-4obs")
    suite_path = ev.Suite("tiny3", "test", [four]).save(tmp_path / "tiny3.json")
    suite = ev.load_suite(suite_path)
    evaluation = runner._Evaluation(suite, ["simpnet", variant], ev.EvalConfig(), tmp_path / "o",
                                    quick=False, models_dir=models_dir, resume=False, workers=0)
    paper = evaluation.options_for(suite.environments[0], "simpnet")
    changed = evaluation.options_for(suite.environments[0], variant)
    assert changed.pop(option) == value and paper.pop(option, None) == paper_value and changed == paper
    run_dir = ev.run_eval(suite_path, planners=["simpnet", variant], out_dir=tmp_path, workers=0,
                          models_dir=models_dir, progress=False, config=ev.EvalConfig(neural_time_limit=0.3))
    assert {r["variant"] for r in current_runs(run_dir)} == {"simpnet", variant}
    table = (run_dir / "table3.md").read_text()
    assert f"S all, {heading} (%) | S hard, {heading} (%)" in table and "anytime" not in table
    assert "Drop in S" not in table  # one obstacle count: no drop to report
    row = json.loads((run_dir / "results.json").read_text())["tables"]["table3"][0]
    assert 0 <= row[f"S_{key}"] <= 100 and "S_anytime" not in row


def test_ray_backend_gives_the_same_runs(tiny_suite, tmp_path):
    ray = pytest.importorskip("ray")
    kwargs = dict(planners=["rrt-connect-1s"], progress=False, config=ev.EvalConfig(fixed_budget=5.0),
                  report=False)
    serial = current_runs(ev.run_eval(tiny_suite, out_dir=tmp_path / "serial", workers=0, **kwargs))
    try:
        on_ray = current_runs(ev.run_eval(tiny_suite, out_dir=tmp_path / "ray", workers=2, backend="ray",
                                          **kwargs))
    finally:
        ray.shutdown()
    key = lambda r: (r["environment"], r["query"])  # noqa: E731
    assert len(on_ray) == len(serial) == 6
    for a, b in zip(sorted(serial, key=key), sorted(on_ray, key=key)):
        assert (a["seed"], a["status"], a["path"]) == (b["seed"], b["status"], b["path"])
    with pytest.raises(ValueError, match="backend"):
        ev.run_eval(tiny_suite, out_dir=tmp_path / "x", backend="threads", **kwargs)


def test_both_collision_backends_give_the_same_runs(tiny_suite, tmp_path):
    # The checker is a setting of the evaluation (recorded per run and in the results header);
    # the two backends have the same verdicts, so a seeded classical plan is the same path.
    kwargs = dict(planners=["rrt-connect-1s"], progress=False, workers=0, report=False)
    runs = {b: current_runs(ev.run_eval(tiny_suite, out_dir=tmp_path / b, **kwargs,
                                        config=ev.EvalConfig(fixed_budget=5.0, checker=b)))
            for b in ("spheres", "fcl")}
    key = lambda r: (r["environment"], r["query"])  # noqa: E731
    assert len(runs["spheres"]) == len(runs["fcl"]) > 0
    for a, b in zip(sorted(runs["spheres"], key=key), sorted(runs["fcl"], key=key)):
        assert (a["checker"], b["checker"]) == ("spheres", "fcl")
        assert a["status"] == b["status"] == "solved"
        np.testing.assert_array_equal(np.array(a["path"]), np.array(b["path"]))
    with pytest.raises(ValueError, match="checker"):
        ev.EvalConfig(checker="bullet")
    with pytest.raises(ValueError, match="other settings"):  # stored runs of the other backend
        ev.run_eval(tiny_suite, out_dir=tmp_path / "fcl", **kwargs, config=ev.EvalConfig(fixed_budget=5.0))


def test_all_is_the_sample_and_hard_includes_the_added_queries(tmp_path):
    toy = suites.build_suite("paper", n_queries=3, min_hard=4)
    suite = ev.Suite("toy", "test", [toy.environment("simple-unseen")])
    qs = suite.environments[0].query_set
    assert qs.n_all == 3 and len(qs) > 3
    run_dir = ev.run_eval(suite, planners=["rrt-connect-1s"], out_dir=tmp_path, workers=0, progress=False,
                          config=ev.EvalConfig(fixed_budget=2.0))
    runs = current_runs(run_dir)
    assert [r["in_all"] for r in sorted(runs, key=lambda r: r["query"])] == [True] * 3 + [False] * (len(qs) - 3)
    stats = json.loads((run_dir / "results.json").read_text())["summary"]["simple-unseen"]["rrt-connect-1s"]
    assert stats["all"]["n"] == 3 and stats["hard"]["n"] == int(qs.hard.sum()) >= 4
    assert all(r["cost_definition"] == "unwrapped-l2" for r in runs)


def test_old_records_are_rescored_from_their_paths(tmp_path):
    from simpnet.eval.records import load_runs

    path = [[-2.48, 0, 0, 0, 0, 0], [2.48, 0, 0, 0, 0, 0]]
    old = {"environment": "e", "query": 0, "variant": "v", "solved": True, "cost": 2 * np.pi - 4.96, "path": path}
    failed = {"environment": "e", "query": 1, "variant": "v", "solved": False, "cost": None, "path": None}
    (tmp_path / "runs.jsonl").write_text(json.dumps(old) + "\n" + json.dumps(failed) + "\n")
    a, b = load_runs(tmp_path)
    assert a["cost"] == pytest.approx(4.96) and a["cost_rescored"] and a["cost_definition"] == "unwrapped-l2"
    assert b["cost"] is None and "cost_rescored" not in b


def test_both_sampler_backends_run_and_are_recorded(tiny_suite, models_dir, tmp_path):
    # The neural planners' sampler backend is a setting (recorded per run, in the results
    # header and in the command that reproduces it). The default, auto, is simpnet.plan's rule:
    # native where the model's .simpnet file exists (this fixture's TorchScript models have none).
    assert ev.EvalConfig().sampler == "auto"
    kwargs = dict(planners=["simpnet"], progress=False, workers=0, models_dir=models_dir)
    runs, dirs = {}, {}
    with pytest.raises(ValueError, match="sampler: 'native' needs"):  # before any run
        ev.run_eval(tiny_suite, out_dir=tmp_path / "x", **kwargs, config=ev.EvalConfig(sampler="native"))
    shipped = Path(__file__).resolve().parents[2] / "models"  # .pt and .simpnet files
    for b, folder in (("native", shipped), ("torchscript", models_dir)):
        dirs[b] = ev.run_eval(tiny_suite, out_dir=tmp_path / b, **{**kwargs, "models_dir": folder},
                              config=ev.EvalConfig(neural_time_limit=0.5, sampler=b))
        runs[b] = current_runs(dirs[b])
    auto = current_runs(ev.run_eval(tiny_suite, out_dir=tmp_path / "auto", **kwargs,
                                    config=ev.EvalConfig(neural_time_limit=0.5)))
    assert {r["sampler"] for r in auto} == {"torchscript"}
    key = lambda r: (r["environment"], r["query"])  # noqa: E731
    assert len(runs["native"]) == len(runs["torchscript"]) == 6
    for a, b in zip(sorted(runs["native"], key=key), sorted(runs["torchscript"], key=key)):
        assert (a["sampler"], b["sampler"]) == ("native", "torchscript")
        assert a["status"] != "error" and b["status"] != "error", (a.get("error"), b.get("error"))
    doc = ev.write_results_doc([dirs["torchscript"]], tmp_path / "results.md")
    assert "sampler backend of the neural planners: torchscript" in doc.read_text()
    assert "--sampler-backend torchscript" in ev.report.default_command(ev.report.load_report(dirs["torchscript"])["config"])
    with pytest.raises(ValueError, match="sampler"):
        ev.EvalConfig(sampler="onnx")


def test_cost_ratios_compare_the_same_queries():
    from simpnet.eval.metrics import cost_ratios

    def run(variant, query, cost, hard=True, in_all=True):
        return {"environment": "e", "query": query, "variant": variant, "solved": cost is not None,
                "cost": cost, "hard": hard, "in_all": in_all}

    records = [run("a", 0, 4.0), run("b", 0, 5.0),      # 0.8
               run("a", 1, 6.0), run("b", 1, 4.0),      # 1.5
               run("a", 2, 2.0), run("b", 2, None),     # b failed: not compared
               run("a", 3, 3.0, hard=False), run("b", 3, 3.0, hard=False),  # 1.0, "all" only
               run("a", 4, 1.0, in_all=False), run("b", 4, 2.0, in_all=False)]  # 0.5, "hard" only
    got = cost_ratios(records, "a", "b")["e"]
    assert got["hard"]["n"] == 3 and got["hard"]["median"] == pytest.approx(0.8)
    assert got["hard"]["share_at_most_0.8"] == pytest.approx(2 / 3)
    assert got["all"]["n"] == 3 and got["all"]["median"] == pytest.approx(1.0)


def test_cost_ratios_take_a_reseeded_references_median_draw():
    from simpnet.eval.metrics import cost_ratios, pool_draws

    def run(variant, cost):
        return {"environment": "e", "query": 0, "variant": variant, "solved": cost is not None, "cost": cost,
                "hard": True, "in_all": True}

    draws = [run(v, c) for v, c in zip(ev.variants.reseeded("rrt-connect-1s"), (10.0, 20.0, None, 16.0, 30.0))]
    records = [run("simpnet", 9.0), *draws]
    assert cost_ratios(records, "simpnet", "rrt-connect-1s")["e"]["hard"]["median"] == pytest.approx(0.9)  # one draw
    pooled = pool_draws(records)
    assert [r["variant"] for r in pooled] == ["simpnet"] + ["rrt-connect-1s"] * 5
    assert records[2]["variant"] == "rrt-connect-1s-seed2"  # the caller's records are left as they were
    # The median of the four solved draws (10, 20, 16, 30): 18.
    assert cost_ratios(pooled, "simpnet", "rrt-connect-1s")["e"]["hard"]["median"] == pytest.approx(0.5)


def test_the_cost_references_reseeded_copies_run_with_seeds_of_their_own_and_stay_out_of_the_tables(tiny_suite,
                                                                                                    tmp_path):
    copies = ev.variants.reseeded(ev.variants.COST_REFERENCE)[1:]
    assert len(copies) == ev.variants.REFERENCE_SEEDS - 1 and set(copies) <= set(ev.DEFAULT_VARIANTS)
    for vid in copies:
        v = ev.VARIANTS[vid]
        base = ev.VARIANTS[v.seed_of]
        assert (v.planner, v.budget, v.options, v.verify) == (base.planner, base.budget, base.options, base.verify)
        assert variants.runs_here(vid, ["rrt-connect-1s"]) and not variants.runs_here(vid, ["simpnet"])
    run_dir = ev.run_eval(tiny_suite, planners=["rrt-connect-1s", copies[0]], out_dir=tmp_path, workers=0,
                          progress=False, config=ev.EvalConfig(fixed_budget=0.5))
    runs = current_runs(run_dir)
    seeds = {(r["environment"], r["query"]): {} for r in runs}
    for r in runs:
        seeds[(r["environment"], r["query"])][r["variant"]] = r["seed"]
    assert all(len(set(s.values())) == 2 for s in seeds.values())  # two draws of each query, two seeds
    table1 = (run_dir / "table1.md").read_text()
    assert "Bi-RRT (0.5 s)" in table1 and "seed 2" not in table1
    assert "\nrrt-connect-1s-seed2\n" in (run_dir / "tiny.ompl.log").read_text()  # its runs are in the benchmark log


def _fake_models(root: Path, names: list[str]) -> None:
    (root / "models").mkdir(parents=True)
    for name in names:
        for ext in ("pt", "simpnet", "json", "md"):
            (root / "models" / f"{name}.{ext}").write_text(f"{name}.{ext}")


def test_results_doc_run_refuses_a_dirty_checkout_and_runs_every_evaluation_on_a_clean_one(monkeypatch, repo_module,
                                                                                           tmp_path):
    import subprocess

    import simpnet._provenance as provenance

    script = repo_module("scripts/results_doc.py")
    # A checkout with the shipped model, one ablation and a model of another planner.
    _fake_models(tmp_path, ["simpnet-complex", "simpnet-complex-3x", "mpnet-complex"])
    monkeypatch.setattr(script, "ROOT", tmp_path)
    calls = []
    monkeypatch.setattr(subprocess, "run", lambda argv, **kw: calls.append((argv, kw)))
    monkeypatch.setattr(provenance, "git_commit", lambda **kw: "abc1234+dirty")
    with pytest.raises(SystemExit, match=r"abc1234\+dirty; commit or stash"):
        script.run_evaluations()
    assert calls == []  # nothing ran on a dirty checkout
    monkeypatch.setattr(provenance, "git_commit", lambda **kw: "abc1234")
    script.run_evaluations()
    assert len(calls) == 3 + 2 and len(script.EVALUATIONS) == 3
    for (argv, kw), command in zip(calls, script.EVALUATIONS):
        assert argv[1:] == command.split()[1:] and Path(argv[0]).name == "simpnet"
        assert kw["cwd"] == script.ROOT and kw["check"] is True
    # Then the suite ablation: the shipped model and each ablation, as simpnet-complex beside the other models.
    for (argv, kw), name in zip(calls[3:], ["simpnet-complex", "simpnet-complex-3x"]):
        assert argv[1:4] == ["eval", "--suite", "paper"] and argv[argv.index("--out") + 1] == f"results/ablations/{name}"
        folder = tmp_path / argv[argv.index("--models") + 1]
        assert sorted(f.name for f in folder.iterdir()) == sorted(f"{m}.{e}" for m in ("simpnet-complex", "mpnet-complex")
                                                                 for e in ("pt", "simpnet", "json", "md"))
        assert (folder / "simpnet-complex.pt").read_text() == f"{name}.pt"
        assert (folder / "simpnet-complex.simpnet").read_text() == f"{name}.simpnet"
        assert (folder / "mpnet-complex.pt").read_text() == "mpnet-complex.pt"
    assert "--sampler-backend torchscript" in script.EVALUATIONS[1]
    # The extended suite: every default variant (the reference's draws too) but IRRT* (1 s), and the anytime ones.
    extended = script.EVALUATIONS[2].split()
    assert extended[:4] == ["simpnet", "eval", "--suite", "extended"] and "--anytime" in extended
    planners = [extended[i + 1] for i, a in enumerate(extended) if a == "--planner"]
    assert planners == [v for v in ev.DEFAULT_VARIANTS if v != "informed-rrt-star-1s"]
    assert set(ev.variants.reseeded("rrt-connect-1s")) <= set(planners)
    assert script.COMMANDS[0] == "python scripts/results_doc.py --run"


def test_the_suite_ablation_counts_every_complex_environment_and_names_the_best(monkeypatch, repo_module, tmp_path):
    script = repo_module("scripts/results_doc.py")
    _fake_models(tmp_path, ["simpnet-complex", "simpnet-complex-3x", "simpnet-complex-half"])
    monkeypatch.setattr(script, "ROOT", tmp_path)
    for name, rounds in (("simpnet-complex", 1), ("simpnet-complex-3x", 2)):  # the cards' DAgger rounds
        (tmp_path / "models" / f"{name}.json").write_text(json.dumps({"dagger": {"rounds": [{}] * (rounds + 1)}}))

    def results(name, solved):  # solved: (all, hard) per environment; 100 queries, 50 hard each
        summary = {env: {"simpnet": {"all": {"n": 100, "solved": a, "S": float(a)},
                                     "hard": {"n": 50, "solved": h, "S": 2.0 * h}}}
                   for env, (a, h) in zip(script.SUITE_ABLATION_ENVS, solved)}
        out = tmp_path / "results" / "ablations" / name / "paper"
        out.mkdir(parents=True)
        (out / "results.json").write_text(json.dumps({"summary": summary}))

    results("simpnet-complex", [(80, 30)] * 5)
    results("simpnet-complex-3x", [(90, 40)] * 4 + [(70, 20)])  # 430 of 500, 180 of 250
    # simpnet-complex-half has no results: it is left out, not counted as zero.
    text = "\n".join(script.suite_ablation_section())
    assert "simpnet-complex-half" not in text
    assert "| 80.0 (60.0) | 80.0 (60.0) | 80.0 (60.0) | 80.0 (60.0) | 80.0 (60.0) | 80.0 % of 500 | 60.0 % of 250 |" in text
    assert "| 70.0 (40.0) | 86.0 % of 500 | 72.0 % of 250 |" in text
    assert "most solved, all queries: simpnet-complex-3x; hard queries: simpnet-complex-3x" in text
    assert "the shipped model solves 6.0 and 12.0 points fewer" in text
    assert "the same 500 queries (250 hard)" in text
    assert "the shipped model (round 0's settings + 1 DAgger round(s))" in text
    assert "`data/oracle-3x` + 2 DAgger round(s) |" in text


def test_the_extended_section_pools_each_groups_workspaces_query_by_query(monkeypatch, repo_module, tmp_path):
    """Two unseen complex workspaces whose query indices overlap: S, median T and the cost ratio
    count every (workspace, query) once; the reference's draws are pooled."""
    script = repo_module("scripts/results_doc.py")
    monkeypatch.setattr(script, "ROOT", tmp_path)
    folder = tmp_path / "results" / "extended"
    folder.mkdir(parents=True)
    envs = [{"name": f"complex-unseen-s{s}", "family": "complex", "seen": False} for s in (1000, 1001)]
    variants = ["simpnet-anytime-hybrid", *ev.variants.reseeded("rrt-connect-1s")]
    (folder / "config.json").write_text(json.dumps({"environments": envs, "variants": variants, "commit": "abc1234",
                                                    "invocations": [{"seconds": 120.0}]}))
    records = []
    for w, env in enumerate(envs):
        for q in range(2):  # hard queries 0, 1 in both workspaces
            for k, variant in enumerate(ev.variants.reseeded("rrt-connect-1s")):
                records.append({"environment": env["name"], "query": q, "variant": variant, "hard": True,
                                "solved": True, "planner_success": True, "cost": 10.0 + k - 2,  # median 10
                                "planning_time": 0.004, "status": "exact", "time_limit": 1.0})
            records.append({"environment": env["name"], "query": q, "variant": "simpnet-anytime-hybrid", "hard": True,
                            "solved": True, "planner_success": True, "cost": 6.0 + 2 * w, "planning_time": 0.001 + 0.002 * w,
                            "status": "exact", "time_limit": 5.0})
    (folder / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    text = "\n".join(script.extended_section())
    assert "24 runs at commit abc1234, 2.0 min" in text
    # Four hybrid runs (two per workspace): median T 2 ms, cost ratios 0.6, 0.6, 0.8, 0.8 -> 0.7.
    assert "| complex-unseen (2) | SIMPNet anytime hybrid (library defaults) | 100.0 | 100.0 | 2.00 ms | 0.50 | 0.700 (4) |" in text
    assert "| complex-unseen (2) | Bi-RRT (fixed) | 100.0 | 100.0 | 4.00 ms | 1.00 |  |" in text
    assert "seed 2" not in text  # the draws are pooled into the reference's row
    assert "Every query was solved by some variant." in text
    runs = [{"environment": "w1", "query": 0, "solved": False}, {"environment": "w1", "query": 0, "solved": True},
            {"environment": "w1", "query": 1, "solved": False}, {"environment": "w2", "query": 0, "solved": True}]
    assert script.unsolved_note(runs).endswith(": 1: 1 of 2 in w1; no group's S can pass 100 % less their share.")
    assert script.extended_section("results/none") == []


def test_an_ablation_shipped_after_dagger_rounds_is_compared_by_its_round_0(repo_module):
    script = repo_module("scripts/results_doc.py")
    plain = {"train": {"n_train": 10, "best_val_loss": 0.5}, "planning": {"success": 0.7}}
    assert script.before_dagger(plain) == (10, 0.5, {"success": 0.7}, 0)
    r0 = {"n_train": 30, "best_val_loss": 0.2, "planning": {"success": 0.8}}
    dagged = {**plain, "dagger": {"rounds": [r0, {"n_train": 40, "best_val_loss": 0.1, "planning": {}}]}}
    assert script.before_dagger(dagged) == (30, 0.2, {"success": 0.8}, 1)


def test_the_hybrid_section_holds_each_hybrid_against_rrtconnect_on_the_same_queries(monkeypatch, repo_module,
                                                                                     tmp_path):
    """Success and median time of both on each subset, and the per-query cost ratio's median over
    the queries both solved (issue 16's criterion, read off the suite's records), RRTConnect's cost
    of a query the median over its five draws (the reference and its reseeded copies)."""
    script = repo_module("scripts/results_doc.py")
    monkeypatch.setattr(script, "ROOT", tmp_path)
    assert ev.variants.reseeded(ev.variants.COST_REFERENCE) == [
        "rrt-connect-1s", "rrt-connect-1s-seed2", "rrt-connect-1s-seed3", "rrt-connect-1s-seed4", "rrt-connect-1s-seed5"]
    records = []
    for q in range(4):
        hard = q < 2
        draws = [(variant, 0.004, cost, not (q == 0 and variant.endswith("seed5")))
                 for variant, cost in zip(ev.variants.reseeded("rrt-connect-1s"), (10.0, 14.0, 14.0, 20.0, 6.0))]
        for variant, t, cost, solved in (*draws, ("rrt-connect", 0.004, 10.0, True),
                                         ("simpnet-anytime-hybrid", 0.002, 7.0 + q, q != 3)):
            records.append({"environment": "complex-unseen", "query": q, "variant": variant, "hard": hard,
                            "solved": solved, "planner_success": solved, "cost": cost if solved else None,
                            "planning_time": t if solved else 1.0, "status": "exact" if solved else "failed",
                            "time_limit": 5.0, "cost_definition": "unwrapped-l2"})
    (tmp_path / "results" / "paper").mkdir(parents=True)
    (tmp_path / "results" / "paper" / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    text = "\n".join(script.hybrid_section(ev.load_runs(tmp_path / "results" / "paper")))
    # Query 0's costs over its four solved draws and the others' over five: median 14 (one draw: 10).
    assert ("| complex-unseen | SIMPNet anytime hybrid (library defaults) | hard (2) | 100.0 | 90.0 | 2.00 ms | "
            "4.00 ms | 0.50 | 0.536 (2) |") in text
    assert "| all (4) | 75.0 | 95.0 | 2.00 ms | 4.00 ms | 0.50 | 0.571 (3) |" in text
    assert "rrt-connect-1s planned each query 5 times" in text
    assert "SIMPNet hybrid" not in text.split("|---|")[-1]  # no records of it: no row
