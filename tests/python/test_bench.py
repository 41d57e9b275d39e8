"""simpnet.bench: bad arguments are refused before any planning."""

import pytest

from simpnet.bench import run_bench


@pytest.mark.parametrize("queries", [0, -1, 1.5, True])
def test_bad_query_counts_are_a_value_error(queries, tmp_path):
    with pytest.raises(ValueError, match="queries"):
        run_bench(["rrt-connect"], ["simple"], queries=queries, out=tmp_path / "b.json")


def test_no_planners_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="planners"):
        run_bench([], ["simple"], queries=1, out=tmp_path / "b.json")


def test_a_tiny_bench_writes_its_report(tmp_path):
    report = run_bench(["rrt-connect"], ["simple"], queries=2, workspace_seeds=(1000,), time_limit=2.0,
                       out=tmp_path / "b.json")
    (row,) = report["results"]
    assert row["runs"] == 2 and row["planner"] == "rrt-connect" and report["cpu"]
    assert (tmp_path / "b.json").is_file()
