"""`simpnet demo`, the README's main job: the shipped model against RRTConnect on hard queries."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

import simpnet
from simpnet import demo, viz, workspaces
from simpnet.cli import app


def test_demo_plans_hard_queries_and_writes_what_it_shows(tmp_path, capsys):
    lines = []
    assert demo.run_demo(out=tmp_path, queries=2, echo=lines.append) == 0
    printed = "\n".join(lines)
    assert "total" in printed and "simpnet-hybrid" in printed
    assert capsys.readouterr().out == ""  # the library prints nothing itself
    record = json.loads((tmp_path / "demo.json").read_text())
    assert len(record["queries"]) == 2 and all(q["hard"] for q in record["queries"])
    assert set(record["plans"]) == set(demo.PLANNERS) == set(record["summary"])
    checker = simpnet.CollisionChecker(simpnet.Robot.ur5e(), workspaces.generate("complex", 1000))
    for query in record["queries"]:
        for name, p in query["plans"].items():
            path = np.asarray(p["path"])
            if p["status"] == "solved":
                np.testing.assert_array_equal(path[0], query["start"])
                np.testing.assert_array_equal(path[-1], query["goal"])
                assert checker.check_path(path, demo.RESOLUTION), name
    # The hybrid (network + classical fallback) and RRTConnect solve these two.
    assert record["summary"]["simpnet-hybrid"]["solved"] == 2
    assert record["summary"]["rrt-connect"]["solved"] == 2
    # The pictures and `simpnet show` read what the demo wrote.
    for name, p in record["plans"].items():
        assert (tmp_path / f"{name}.png").is_file() == (p["status"] == "solved")
    np.testing.assert_allclose(viz.load_path(tmp_path / "demo.json", planner="rrt-connect"),
                               record["plans"]["rrt-connect"]["path"])


def test_demo_bad_arguments():
    with pytest.raises(ValueError, match="queries"):
        demo.run_demo(queries=0, pictures=False)
    result = CliRunner().invoke(app, ["demo", "--queries", "0"])
    assert result.exit_code != 0 and "queries" in result.output
