"""One entry point for every planner: ``simpnet.plan(start, goal, scene, planner=...)``.

Classical planners (OMPL 1.5, in the C++ core) and the neural planners (``simpnet.neural``)
share the collision checker, the motion-check resolution and the result type
(``simpnet._core.PlanResult``).
"""

from __future__ import annotations

import importlib
import math
import numbers
from typing import Any

from simpnet import _core

NEURAL_PLANNERS: tuple[str, ...] = ("simpnet", "simpnet-relaxedfk", "mpnet", "kg-planner")
"""Planners that ask a learned sampler (need a model; see ``simpnet.neural``)."""

CLASSICAL_PLANNERS: tuple[str, ...] = tuple(_core.classical_planner_names())
"""OMPL planners: "rrt-connect" (the paper's Bi-RRT), "rrt-star", "informed-rrt-star",
"bit-star"."""

PLANNERS: tuple[str, ...] = NEURAL_PLANNERS + CLASSICAL_PLANNERS
"""Every name ``plan`` accepts."""

# Keyword options plan() passes on to plan_classical (besides time_limit and seed).
_CLASSICAL_OPTIONS = frozenset({"resolution", "simplify", "range", "max_iterations", "min_iterations",
                                "log_level"})


def _check_classical_arguments(time_limit: Any, seed: Any, options: dict[str, Any]) -> None:
    """Types and ranges the binding would otherwise report as a TypeError without the name."""
    def real(value: Any) -> float:
        try:
            ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
            return float(value) if ok else math.nan
        except OverflowError:
            return math.nan

    if not (math.isfinite(real(time_limit)) and real(time_limit) > 0):
        raise ValueError(f"time_limit: expected a finite number > 0, got {time_limit!r}")
    for name in ("seed", "max_iterations", "min_iterations"):
        value = seed if name == "seed" else options.get(name, 0)
        if value is None and name == "seed":
            continue
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 0 <= value < 2**32:
            raise ValueError(f"{name}: expected {'None or ' if name == 'seed' else ''}an integer "
                             f"in [0, 2**32), got {value!r}")
    for name in ("resolution", "range"):
        if name in options and not math.isfinite(real(options[name])):
            raise ValueError(f"{name}: expected a finite number, got {options[name]!r}")
    if not isinstance(options.get("simplify", True), bool):
        raise ValueError(f"simplify: expected True or False, got {options['simplify']!r}")
    if not isinstance(options.get("log_level", ""), str):
        raise ValueError(f"log_level: expected a string, got {options['log_level']!r}")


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
         **options: Any) -> _core.PlanResult:
    """Plan a collision-free joint-space path from ``start`` to ``goal``.

    Args:
        start, goal: (dof,) configurations in radians.
        scene: a ``Scene`` (a ``CollisionChecker`` is built for it) or a ``CollisionChecker``
            (reused as is: cheaper when planning many queries in one workspace).
        planner: one of ``PLANNERS``. Classical names run OMPL in the C++ core; neural names
            call ``simpnet.neural.plan_neural``.
        robot: the robot (default ``Robot.ur5e()``); must be None when ``scene`` is a checker.
        model: the learned sampler for the neural planners; must be None for classical ones.
        time_limit: wall-clock seconds for the whole call (> 0).
        seed: makes the run reproducible where the planner allows it (see
            ``simpnet._core.plan_classical`` for the classical planners).
        **options: planner options. Classical: ``resolution`` (motion-check step, rad, default
            0.05), ``simplify`` (default True), ``range`` (rad, 0 = OMPL's default),
            ``max_iterations`` (0 = none), ``min_iterations`` (stop once solved after this many,
            0 = off), ``log_level`` (OMPL output). Neural options go to
            ``simpnet.neural.plan_neural``, which rejects the ones it does not know.

    Returns:
        A ``PlanResult``: ``status`` ("solved", "timeout", "invalid_start", "invalid_goal",
        "failed"), ``path`` (N, dof) from start to goal, ``planning_time``, ``cost``, ``stats``.

    Raises:
        ValueError: an unknown planner or option, wrong shapes, NaN, a goal outside the robot's
            bounds, a model given to a classical planner.
        NotImplementedError: a neural planner while ``simpnet.neural`` is not available.
    """
    if not isinstance(planner, str) or planner not in PLANNERS:
        raise ValueError(f"planner: expected one of {', '.join(map(repr, PLANNERS))}, got {planner!r}")
    if planner in CLASSICAL_PLANNERS:
        unknown = sorted(set(options) - _CLASSICAL_OPTIONS)
        if unknown:
            raise ValueError(f"{unknown[0]}: not an option of the classical planner {planner!r} "
                             f"(expected {', '.join(sorted(_CLASSICAL_OPTIONS))})")
        if model is not None:
            raise ValueError(f"model: the classical planner {planner!r} takes no model (expected None)")
        _check_classical_arguments(time_limit, seed, options)
        checker = _checker_for(scene, robot)
        return _core.plan_classical(checker, start, goal, planner=planner, time_limit=time_limit,
                                    seed=seed, **options)
    checker = _checker_for(scene, robot)
    try:
        neural = importlib.import_module("simpnet.neural")
    except ModuleNotFoundError as error:
        if error.name != "simpnet.neural":
            raise
        raise NotImplementedError(
            f"planner {planner!r}: the neural planners (simpnet.neural) are not available in "
            f"this build; use one of {', '.join(map(repr, CLASSICAL_PLANNERS))}") from None
    return neural.plan_neural(checker, start, goal, planner=planner, model=model,
                              time_limit=time_limit, seed=seed, **options)


__all__ = ["CLASSICAL_PLANNERS", "NEURAL_PLANNERS", "PLANNERS", "plan"]
