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


def test_ab_builds_names_a_folder_without_the_library(tmp_path, capsys, repo_module):
    ab = repo_module("bench/ab_builds.py")
    (tmp_path / "before").mkdir()
    with pytest.raises(SystemExit):
        ab.main(["/bin/true", str(tmp_path / "before"), str(tmp_path / "before")])
    assert f"{tmp_path / 'before'}: expected a folder with libsimpnet_core.so*" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        ab.main(["/bin/true", str(tmp_path), str(tmp_path), "--rounds", "0"])
    assert "--rounds: expected >= 1, got 0" in capsys.readouterr().err
