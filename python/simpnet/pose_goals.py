"""Pose goals: ``simpnet.plan(start, simpnet.Pose(position, quat_xyzw), scene, ...)``.

A pose goal is turned into joint goals by inverse kinematics (``simpnet.ik_solutions``, KDL's
Levenberg-Marquardt solver with seeded restarts, every solution collision-free for the
checker), then planned to with the requested planner. The rule for which joint goal is used:

1. up to ``ik_solutions`` (default 8) distinct collision-free solutions are computed (at least
   ``ik_min_distance`` = 0.1 rad apart, joint-space L2; the first solver run starts from
   ``start``, the others from random configurations seeded with ``seed``);
2. they are ordered by joint-space distance from ``start``, nearest first;
3. each is planned to in turn, with the time left of ``time_limit``; the first solved plan is
   returned (its path ends at that solution).

The result's ``planning_time`` covers the IK and every attempt; ``stats`` gains
``ik_solutions`` (how many were found), ``ik_time`` (s) and ``goal_index`` (which one the
result planned to, 0 = nearest; -1 when none was tried). No IK solution: status
``invalid_goal`` with a message saying so.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from simpnet import _core

__all__ = ["Pose", "plan_to_pose"]


def _vector(value: Any, n: int, name: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected {n} numbers, got {value!r}") from None
    if v.shape != (n,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: expected {n} finite numbers, got shape {v.shape}")
    return v


@dataclass(frozen=True)
class Pose:
    """A target frame for the robot's tip link, in the robot's base (world) frame.

    ``position`` (3,) in metres; ``quat_xyzw`` (4,) the orientation (normalised here), or None
    for a position-only goal (any orientation of the tip)."""

    position: np.ndarray
    quat_xyzw: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _vector(self.position, 3, "position"))
        if self.quat_xyzw is not None:
            q = _vector(self.quat_xyzw, 4, "quat_xyzw")
            norm = float(np.linalg.norm(q))
            if norm < 1e-9:
                raise ValueError("quat_xyzw: expected a non-zero quaternion (x, y, z, w)")
            object.__setattr__(self, "quat_xyzw", q / norm)


def plan_to_pose(start: Any, goal: Pose, checker: _core.CollisionChecker,
                 plan_joint_goal: Callable[..., _core.PlanResult], *, time_limit: float,
                 seed: int | None, ik_solutions: int = 8, ik_min_distance: float = 0.1,
                 **options: Any) -> _core.PlanResult:
    """Plan from ``start`` to one of the IK solutions of ``goal`` (the rule in this module's
    docstring). ``plan_joint_goal(start, joint_goal, time_limit, **options)`` plans to one
    solution (``simpnet.plan`` passes itself, with the planner, model, seed and backend bound);
    ``options`` go to it."""
    robot = checker.robot
    start = _vector(start, robot.dof, "start")
    if not (isinstance(time_limit, (int, float)) and time_limit > 0):
        raise ValueError(f"time_limit: expected a number > 0 (s), got {time_limit!r}")
    began = time.perf_counter()
    goals = _core.ik_solutions(robot, goal.position, goal.quat_xyzw, checker, seed, initial=start,
                               max_solutions=ik_solutions, min_distance=ik_min_distance)
    goals = goals[np.argsort(np.linalg.norm(goals - start, axis=1), kind="stable")]
    ik_time = time.perf_counter() - began
    stats = {"ik_solutions": len(goals), "ik_time": ik_time, "goal_index": -1}
    if len(goals) == 0:
        return _core.PlanResult(status="invalid_goal", planning_time=ik_time, stats=stats,
                                max_velocity=robot.max_velocity,
                                message="no collision-free IK solution for the pose goal "
                                        f"(position {goal.position.tolist()}, quat_xyzw "
                                        f"{None if goal.quat_xyzw is None else goal.quat_xyzw.tolist()})")
    result = None
    for index, joint_goal in enumerate(goals):
        left = time_limit - (time.perf_counter() - began)
        if left <= 0:
            break
        result = plan_joint_goal(start, joint_goal, left, **options)
        stats["goal_index"] = index
        if result.success or result.status == "invalid_start":
            break
    if result is None:
        return _core.PlanResult(status="timeout", planning_time=time.perf_counter() - began,
                                stats=stats, max_velocity=robot.max_velocity)
    return _core.PlanResult(status=result.status, path=result.path if result.success else None,
                            planning_time=time.perf_counter() - began, cost=result.cost,
                            message=result.message, stats={**result.stats, **stats},
                            max_velocity=result.max_velocity)
