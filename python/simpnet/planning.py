"""One entry point for every planner: ``simpnet.plan(start, goal, scene, planner=...)``.

Classical planners (OMPL 1.5, in the C++ core) and the neural planners (``simpnet.neural``)
share the collision checker, the motion-check resolution and the result type
(``simpnet._core.PlanResult``). Which planners exist is ``simpnet.planners.REGISTRY``; the
options of each kind are the fields of ``_core.ClassicalPlannerOptions`` and
``_core.NeuralPlannerOptions`` (defaults and ranges live there, in C++).
"""

from __future__ import annotations

from typing import Any

from simpnet import _core, planners
from simpnet.planners import CLASSICAL_PLANNERS, NEURAL_PLANNERS, PLANNERS
from simpnet.pose_goals import Pose, plan_to_pose


def _checker_for(scene: Any, robot: Any) -> _core.CollisionChecker:
    if isinstance(scene, _core.CollisionChecker):
        if robot is not None:
            raise ValueError("robot: pass robot=None with a CollisionChecker (it has its robot); "
                             "give a Scene to plan with another robot")
        return scene
    if not isinstance(scene, _core.Scene):
        raise ValueError(f"scene: expected a simpnet.Scene or a simpnet.CollisionChecker, "
                         f"got {type(scene).__name__}")
    if robot is None:
        robot = _core.Robot.ur5e()
    elif not isinstance(robot, _core.Robot):
        raise ValueError(f"robot: expected a simpnet.Robot or None, got {type(robot).__name__}")
    return _core.CollisionChecker(robot, scene)


def plan(start: Any, goal: Any, scene: Any, planner: str = "simpnet", *, robot: Any = None,
         model: Any = None, time_limit: float = 5.0, seed: int | None = None,
         backend: str | None = None, **options: Any) -> _core.PlanResult:
    """Plan a collision-free joint-space path from ``start`` to ``goal``.

    Args:
        start: (dof,) configuration in radians.
        goal: (dof,) configuration, or a ``simpnet.Pose`` for the tip link: planned to one of
            its IK solutions (the rule and the ``ik_solutions`` option: ``simpnet.pose_goals``).
        scene: a ``Scene`` (a ``CollisionChecker`` is built for it) or a ``CollisionChecker``
            (reused as is: cheaper when planning many queries in one workspace).
        planner: one of ``PLANNERS`` (``simpnet.planners.REGISTRY``).
        robot: the robot (default ``Robot.ur5e()``); must be None when ``scene`` is a checker.
        model: the learned sampler for the neural planners; must be None for classical ones.
        time_limit: wall-clock seconds for the whole call (> 0).
        backend: neural planners' sampler backend, "native" or "torchscript" (None: native when
            the model's .simpnet file exists; see ``simpnet.neural.plan_neural``).
        seed: makes the run reproducible where the planner allows it (see
            ``simpnet._core.plan_classical`` for the classical planners).
        **options: planner options: the fields of ``_core.ClassicalPlannerOptions``
            (resolution, simplify, range, max_iterations, min_iterations, log_level) or, for the
            neural planners, of ``_core.NeuralPlannerOptions`` plus ``obstacles`` (see
            ``simpnet.neural.plan_neural``). An unknown option is a ValueError naming it.

    Returns:
        A ``PlanResult``: ``status`` ("solved", "timeout", "invalid_start", "invalid_goal",
        "failed"), ``path`` (N, dof) from start to goal, ``planning_time``, ``cost``, ``stats``,
        ``message``.

    Raises:
        ValueError: an unknown planner or option, wrong shapes, NaN, a goal outside the robot's
            bounds, a model given to a classical planner.
    """
    spec = planners.spec(planner)
    checker = _checker_for(scene, robot)
    if isinstance(goal, Pose):
        def to_joint_goal(s: Any, g: Any, limit: float, **joint_options: Any) -> _core.PlanResult:
            return plan(s, g, checker, planner, model=model, time_limit=limit, seed=seed,
                        backend=backend, **joint_options)

        return plan_to_pose(start, goal, checker, to_joint_goal, time_limit=time_limit, seed=seed,
                            **options)
    if not spec.neural:
        if model is not None:
            raise ValueError(f"model: the classical planner {planner!r} takes no model (expected None)")
        if backend is not None:
            raise ValueError(f"backend: the classical planner {planner!r} has no sampler backend (expected None)")
        config = _core.ClassicalPlannerOptions(planner=planner, time_limit=time_limit, seed=seed, **options)
        return _core.plan_classical(checker, start, goal, config)
    from simpnet import neural  # noqa: PLC0415 - neural imports torch only when a model loads

    return neural.plan_neural(checker, start, goal, planner=planner, model=model,
                              time_limit=time_limit, seed=seed, backend=backend, **options)


__all__ = ["CLASSICAL_PLANNERS", "NEURAL_PLANNERS", "PLANNERS", "plan"]
