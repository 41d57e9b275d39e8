"""result.trajectory(): time-optimal on the checked path, within the limits, at rest at the ends."""

import csv
import subprocess
import sys

import numpy as np
import pytest

import simpnet
from simpnet.trajectory import DEFAULT_ACCELERATION_FACTOR, time_parameterize


@pytest.fixture(scope="module")
def solved(robot, table_scene):
    scene = table_scene.copy()
    scene.add_box([-0.6, 0.0, 0.45], [0.2, 0.1, 0.4], name="wall")
    start = np.array([-1.2, -1.2, 1.2, -1.57, -1.57, 0.0])
    goal = np.array([1.2, -1.2, 1.2, -1.57, -1.57, 0.3])
    result = simpnet.plan(start, goal, scene, "rrt-connect", seed=2)
    assert result.success and len(result.path) >= 3  # the wall makes it turn
    return result, simpnet.CollisionChecker(robot, scene)


def test_trajectory_respects_the_limits_rests_and_stays_on_the_checked_path(robot, solved):
    result, checker = solved
    traj = result.trajectory()
    v_max = robot.max_velocity
    a_max = DEFAULT_ACCELERATION_FACTOR * v_max
    assert np.allclose(traj.max_velocity, v_max) and np.allclose(traj.max_acceleration, a_max)
    n, dof = traj.q.shape
    assert traj.t.shape == (n,) and traj.qd.shape == traj.qdd.shape == (n, dof)
    assert np.all(np.diff(traj.t) > 0) and traj.t[0] == 0
    assert np.all(np.abs(traj.qd) <= v_max * (1 + 1e-9))
    assert np.all(np.abs(traj.qdd) <= a_max * (1 + 1e-9))
    assert np.allclose(traj.q[0], result.path[0]) and np.allclose(traj.q[-1], result.path[-1])
    assert np.all(traj.qd[0] == 0) and np.all(traj.qd[-1] == 0)
    # Every waypoint is a sample, at rest; every sample passes the fine check.
    for w in result.path:
        k = np.argmin(np.linalg.norm(traj.q - w, axis=1))
        assert np.allclose(traj.q[k], w) and np.allclose(traj.qd[k], 0)
    assert checker.check_path(traj.q, 0.01)
    # Velocities integrate to positions (the samples are one consistent motion).
    dq = np.diff(traj.q, axis=0)
    mid_v = 0.5 * (traj.qd[1:] + traj.qd[:-1]) * np.diff(traj.t)[:, None]
    assert np.abs(dq - mid_v).max() < 2e-3


def test_time_optimal_per_segment_and_custom_limits(solved):
    result, _ = solved
    # One straight joint move of 1 rad at v = 1, a = 2: 0.5 s up, 0.5 s at speed, 0.5 s down.
    one = time_parameterize([[0.0, 0.0], [1.0, 0.0]], 1.0, 2.0, dt=0.001)
    assert one.duration == pytest.approx(1.0 + 0.5, abs=1e-9)
    assert np.abs(one.qd).max() == pytest.approx(1.0, abs=1e-6)
    # Slower limits: a longer trajectory that stays inside them.
    slow = result.trajectory(max_velocity=0.5, max_acceleration=1.0)
    fast = result.trajectory()
    assert slow.duration > fast.duration
    assert np.all(np.abs(slow.qd) <= 0.5 + 1e-9) and np.all(np.abs(slow.qdd) <= 1.0 + 1e-9)
    jerk = result.trajectory(max_jerk=20.0)
    assert jerk.duration > fast.duration


def test_trajectory_bad_input(solved):
    result, _ = solved
    with pytest.raises(ValueError, match="max_velocity"):
        result.trajectory(max_velocity=[1, 2])
    with pytest.raises(ValueError, match="max_acceleration"):
        result.trajectory(max_acceleration=-1)
    with pytest.raises(ValueError, match="dt"):
        result.trajectory(dt=0)
    blocked = simpnet._core.PlanResult(status="failed")
    with pytest.raises(ValueError, match="solved"):
        blocked.trajectory()
    # A robot whose URDF gives no velocity limits: the default cannot be guessed.
    no_limits = simpnet._core.PlanResult(status="solved", path=[[0, 0], [1, 1]],
                                         max_velocity=[np.nan, 1.0])
    with pytest.raises(ValueError, match="max_velocity"):
        no_limits.trajectory()
    assert no_limits.trajectory(max_velocity=1.0).duration > 0


def test_plan_cli_writes_the_trajectory_csv(tmp_path):
    out = tmp_path / "traj.csv"
    cmd = [sys.executable, "-m", "simpnet.cli", "plan", "--start", "-1.2,-1.2,1.2,-1.57,-1.57,0",
           "--goal", "1.2,-1.2,1.2,-1.57,-1.57,0.3", "--family", "simple", "--seed", "1000",
           "--plan-seed", "1", "--trajectory", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    with out.open() as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert header[0] == "t" and "q_shoulder_pan_joint" in header and "qdd_wrist_3_joint" in header
    assert data.shape[1] == 1 + 3 * 6 and data[0, 0] == 0.0
    assert np.allclose(data[-1, 1:7], [1.2, -1.2, 1.2, -1.57, -1.57, 0.3])
    again = subprocess.run(cmd, capture_output=True, text=True)
    assert again.returncode == 2 and "--trajectory" in again.stderr  # no overwrite without --force


def test_show_plots_a_trajectory_csv(tmp_path, robot, solved):
    # plan --trajectory's CSV reads back exactly, and `simpnet show --trajectory` plots it.
    from typer.testing import CliRunner

    from simpnet import viz
    from simpnet.cli import app
    from simpnet.trajectory import Trajectory

    result, _ = solved
    traj = result.trajectory()
    csv_file = traj.save_csv(tmp_path / "traj.csv", robot.joint_names)
    back, names = Trajectory.load_csv(csv_file)
    assert names == list(robot.joint_names)
    for field in ("t", "q", "qd", "qdd"):
        np.testing.assert_array_equal(getattr(back, field), getattr(traj, field))
    png = viz.plot_trajectory(traj, tmp_path / "direct.png", joint_names=robot.joint_names)
    assert png.stat().st_size > 10_000
    res = CliRunner().invoke(app, ["show", "--trajectory", str(csv_file), "--output", str(tmp_path / "t.png")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "t.png").stat().st_size > 10_000
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a trajectory CSV"):
        Trajectory.load_csv(bad)
    res = CliRunner().invoke(app, ["show", "--trajectory", str(csv_file)])  # no --output .png
    assert res.exit_code != 0 and "--trajectory" in str(res.exception)
