"""Anytime neural planning (SPEC.md 5.7) and the paper mode it must leave alone.

The golden file tests/data/paper_mode_golden.json holds seeded paper-mode plans (pure and
hybrid) of a model-independent Python sampler on the authors' unseen complex layout, checked by
FCL (exact, so independent of the sphere model), written by ``python test_anytime.py
--regenerate`` on the code before anytime mode existed. Paper mode must reproduce every status,
path and counter of it.
"""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import simpnet
from simpnet import _core, workspaces

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "paper_mode_golden.json"
COUNTERS = ("collision_checks", "motion_checks", "network_calls", "samples", "steps", "replans",
            "fallback_calls", "fallback_used")


def noisy_step_sampler(features, q, target, boxes, mask, seed):
    """A step of at most 0.6 rad toward the target plus N(0, 0.25) noise drawn from ``seed``:
    stochastic like a dropout network, reproducible like a seeded one."""
    rng = np.random.default_rng(seed)
    d = target - q
    n = np.linalg.norm(d, axis=1, keepdims=True)
    return (q + d * np.minimum(1.0, 0.6 / np.maximum(n, 1e-9)) + rng.normal(0, 0.25, q.shape)).astype(np.float32)


def golden_problems():
    robot = simpnet.Robot.ur5e()
    scene = workspaces.generate_layout("complex", workspaces.PAPER_UNSEEN_LAYOUT)
    checker = simpnet.CollisionChecker(robot, scene, backend="fcl")
    queries = workspaces.sample_queries(robot, scene, 40, seed=5, checker=checker)
    hard = np.flatnonzero(workspaces.hard_mask(checker, queries, 0.05))[:16]
    return checker, [(int(i), queries[i, 0], queries[i, 1]) for i in hard]


def paper_plan(checker, start, goal, seed, **options):
    return _core.plan_neural(checker, start, goal, noisy_step_sampler, feature_kind="none", seed=seed,
                             max_steps=60, time_limit=30.0, **{"proposals": 1, **options})


def golden_runs(**options):
    checker, problems = golden_problems()
    out = []
    for fallback in (False, True):
        for i, start, goal in problems:
            r = paper_plan(checker, start, goal, seed=i, fallback=fallback, **options)
            out.append({"query": i, "fallback": fallback, "status": r.status,
                        "path": np.asarray(r.path).tolist(),
                        **{k: int(r.stats[k]) for k in COUNTERS}})
    return out


def test_paper_mode_reproduces_the_plans_made_before_anytime_existed():
    golden = json.loads(GOLDEN.read_text())
    # The hybrid's paths as joined: the golden file predates simplify_fallback (on by default).
    runs = golden_runs(anytime=False, simplify_fallback=False)
    assert len(runs) == len(golden) == 32
    assert {r["status"] for r in golden} == {"solved", "failed"}  # both outcomes are covered
    for new, old in zip(runs, golden):
        assert (new["query"], new["fallback"], new["status"]) == (old["query"], old["fallback"], old["status"])
        # The fallback's RRTConnect simplifies its path with the validators remembering verdicts
        # (since 2e6e97a, after the golden file): the same path from fewer checks.
        checks = ("collision_checks", "motion_checks") if new["fallback"] else ()
        assert {k: new[k] for k in COUNTERS if k not in checks} == {k: old[k] for k in COUNTERS if k not in checks}
        assert all(new[k] <= old[k] for k in checks), new["query"]
        np.testing.assert_allclose(np.asarray(new["path"]).reshape(-1, 6),
                                   np.asarray(old["path"]).reshape(-1, 6), rtol=0, atol=1e-12)


def test_anytime_is_off_by_default():
    assert _core.NeuralPlannerOptions().anytime is False
    assert "anytime" in _core.NeuralPlannerOptions.fields
    with pytest.raises(ValueError, match="anytime"):
        _core.NeuralPlannerOptions(anytime="yes")


def test_anytime_restarts_what_paper_mode_gives_up_on():
    checker, problems = golden_problems()
    golden = json.loads(GOLDEN.read_text())
    failed = [p for p, g in zip(problems, golden) if g["status"] == "failed"]
    assert len(failed) >= 4
    solved = 0
    for i, start, goal in failed:
        r = paper_plan(checker, start, goal, seed=i, anytime=True)
        assert r.status in ("solved", "timeout")  # never "failed": it plans until the limit
        assert r.stats["restarts"] >= 1 and r.stats["replans"] > 5
        if r.success:
            solved += 1
            assert checker.check_path(r.path, 0.05)
            assert r.cost == pytest.approx(simpnet.path_length(r.path))
    assert solved >= len(failed) // 2  # restarts with fresh proposals solve most of them


def stuck_sampler(features, q, target, boxes, mask, seed):
    """Proposes the state it was given: the chains never join."""
    return q.astype(np.float32)


def test_anytime_at_the_limit_is_a_timeout_and_paper_mode_counts_no_restarts():
    scene = simpnet.Scene()
    scene.add_box([-0.62, -0.13, 0.25], [0.12, 0.12, 0.5])  # the wrist hits it panning -1 -> 1
    checker = simpnet.CollisionChecker(simpnet.Robot.ur5e(), scene, backend="fcl")
    start, goal = (np.array([pan, -1.2, 1.2, -1.57, -1.57, 0.0]) for pan in (-1.0, 1.0))
    assert checker.is_valid(start) and checker.is_valid(goal) and not checker.check_motion(start, goal)
    paper = _core.plan_neural(checker, start, goal, stuck_sampler, feature_kind="none", seed=1,
                              max_steps=5, time_limit=30.0)
    assert paper.status == "failed" and paper.stats["restarts"] == 0 and paper.stats["network_calls"] == 5
    anytime = _core.plan_neural(checker, start, goal, stuck_sampler, feature_kind="none", seed=1,
                                max_steps=5, time_limit=0.3, anytime=True)
    assert anytime.status == "timeout"
    assert anytime.stats["restarts"] >= 2 and anytime.stats["restarts_from_partial"] == 0  # none to repair
    # Every episode a fresh search of max_steps calls, the last one cut short by the limit.
    assert 5 * anytime.stats["restarts"] < anytime.stats["network_calls"] <= 5 * (anytime.stats["restarts"] + 1)
    assert 0.3 <= anytime.planning_time < 0.3 + 0.2


def test_plan_takes_anytime(table_scene):
    start = np.array([-1.0, -1.2, 1.0, 0.0, 0.0, 0.0])
    goal = np.array([1.0, -1.2, 1.0, 0.0, 0.0, 0.0])
    r = simpnet.plan(start, goal, table_scene, "simpnet", seed=3, anytime=True, try_direct=False)
    assert r.success and "restarts" in r.stats


def test_cli_plan_anytime():
    import subprocess

    base = [sys.executable, "-m", "simpnet.cli", "plan", "--start", "-1.0,-1.2,1.2,-1.57,-1.57,0",
            "--goal", "1.0,-1.2,1.2,-1.57,-1.57,0", "--family", "complex", "--seed", "1000",
            "--time-limit", "1"]
    r = subprocess.run(base + ["--planner", "simpnet", "--anytime", "--plan-seed", "1"],
                       capture_output=True, text=True)
    assert r.returncode in (0, 1), r.stderr
    summary = json.loads(r.stdout)
    assert summary["status"] in ("solved", "timeout") and "restarts" in summary["stats"]
    r = subprocess.run(base + ["--planner", "rrt-connect", "--anytime"], capture_output=True, text=True)
    assert r.returncode == 2 and "--anytime: only for the neural planners" in r.stderr
    r = subprocess.run(base + ["--planner", "simpnet", "--anytime", "--fallback-after", "0.05"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "--fallback-after: only with --fallback and --anytime" in r.stderr
    r = subprocess.run(base + ["--planner", "simpnet", "--anytime", "--fallback", "--fallback-after", "0.05",
                               "--plan-seed", "1"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["status"] == "solved"


def test_cli_plan_verify_resolution():
    import subprocess

    base = [sys.executable, "-m", "simpnet.cli", "plan", "--start", "-1.0,-1.2,1.2,-1.57,-1.57,0",
            "--goal", "1.0,-1.2,1.2,-1.57,-1.57,0", "--family", "complex", "--seed", "1000",
            "--time-limit", "2", "--plan-seed", "1"]
    r = subprocess.run(base + ["--planner", "simpnet", "--fallback", "--verify-resolution", "0.002"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["status"] == "solved" and "whole_query_fallback" in summary["stats"]
    for args, message in ((["--planner", "rrt-connect", "--verify-resolution", "0.002"],
                           "--verify-resolution: only for the neural planners"),
                          (["--planner", "simpnet", "--verify-resolution", "-1"], "verify_resolution: expected 0 (off)")):
        r = subprocess.run(base + args, capture_output=True, text=True)
        assert r.returncode == 2 and message in r.stderr, r.stderr



def test_cli_plan_corner_cuts():
    import subprocess

    base = [sys.executable, "-m", "simpnet.cli", "plan", "--start", "-1.0,-1.2,1.2,-1.57,-1.57,0",
            "--goal", "1.0,-1.2,1.2,-1.57,-1.57,0", "--family", "complex", "--seed", "1000",
            "--time-limit", "2", "--plan-seed", "1", "--fallback"]
    cut = {}
    for halvings in ("0", "3"):
        r = subprocess.run(base + ["--planner", "simpnet", "--corner-cuts", halvings], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        cut[halvings] = json.loads(r.stdout)
        assert cut[halvings]["status"] == "solved"
    # Off: no corner is cut. The cost of the cut path is no more than the uncut one's would be
    # (asserted in C++ on one plan); here the option reaches the planner.
    assert cut["0"]["stats"]["corner_cut"] == 0 and cut["0"]["stats"]["cut_time"] == 0
    assert "corner_cut" in cut["3"]["stats"]
    # Shortcutting: off, it never runs; the default (1 round) runs on the non-direct path.
    short = {}
    for rounds in ("0", None):
        r = subprocess.run(base + ["--planner", "simpnet"] + (["--shortcut-rounds", rounds] if rounds else []),
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        short[rounds] = json.loads(r.stdout)
        assert short[rounds]["status"] == "solved"
    assert short["0"]["stats"]["shortcut"] == 0 and short["0"]["stats"]["shortcut_time"] == 0
    if short[None]["stats"]["direct"] == 0 and short[None]["stats"]["simplified"] == 0:
        assert short[None]["stats"]["shortcut_time"] > 0
    for args, message in ((["--planner", "rrt-connect", "--corner-cuts", "2"], "--corner-cuts: only for the neural planners"),
                          (["--planner", "simpnet", "--corner-cuts", "17"], "corner_cuts: expected an integer in [0, 16]"),
                          (["--planner", "rrt-connect", "--shortcut-rounds", "2"],
                           "--shortcut-rounds: only for the neural planners"),
                          (["--planner", "simpnet", "--shortcut-rounds", "65"],
                           "shortcut_rounds: expected an integer in [0, 64]")):
        r = subprocess.run(base[:-1] + args, capture_output=True, text=True)
        assert r.returncode == 2 and message in r.stderr, r.stderr


def test_cli_plan_encoder_dropout():
    import subprocess

    base = [sys.executable, "-m", "simpnet.cli", "plan", "--start", "-1.0,-1.2,1.2,-1.57,-1.57,0",
            "--goal", "1.0,-1.2,1.2,-1.57,-1.57,0", "--family", "complex", "--seed", "1000",
            "--time-limit", "2", "--plan-seed", "1"]
    for flag in ("--encoder-dropout", "--no-encoder-dropout"):
        r = subprocess.run(base + ["--planner", "simpnet", "--fallback", flag], capture_output=True, text=True)
        assert r.returncode == 0 and json.loads(r.stdout)["status"] == "solved", r.stderr
    for args, message in ((["--planner", "rrt-connect", "--encoder-dropout"],
                           "--encoder-dropout: only for the neural planners"),
                          (["--planner", "kg-planner", "--no-encoder-dropout"],
                           "encoder_dropout: the kg-planner sampler")):
        r = subprocess.run(base + args, capture_output=True, text=True)
        assert r.returncode == 2 and message in r.stderr, r.stderr


if __name__ == "__main__" and "--regenerate" in sys.argv:
    GOLDEN.write_text(json.dumps(golden_runs(), indent=0) + "\n")
    print(f"wrote {GOLDEN}")
