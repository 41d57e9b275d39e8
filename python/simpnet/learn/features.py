"""Node features (SPEC section 4): the planner's C++ definition, plus a numpy reference.

Training calls :func:`node_features_batch`, which is ``simpnet._core.node_features_batch``:
the same C++ code the neural planner runs before each sampler call, so the network is trained
on exactly the inputs it sees when planning. :func:`reference_node_features` restates the
definition in numpy; the tests check the two agree.
"""

from __future__ import annotations

import numpy as np

from simpnet import _core

FEATURE_KINDS = ("full", "relaxed", "none")
_COUNT = {"full": 16, "relaxed": 6, "none": 0}


def feature_count(kind: str) -> int:
    """Values per node: 16 ("full"), 6 ("relaxed") or 0 ("none")."""
    if kind not in _COUNT:
        raise ValueError(f"kind: expected one of {FEATURE_KINDS}, got {kind!r}")
    return _COUNT[kind]


def node_features_batch(robot: _core.Robot, q: np.ndarray, q_goal: np.ndarray, kind: str) -> np.ndarray:
    """(N, dof, F) float32 features of states ``q`` (N, dof) towards goals ``q_goal`` (N, dof)."""
    feature_count(kind)
    q = np.ascontiguousarray(q, dtype=np.float64)
    q_goal = np.ascontiguousarray(q_goal, dtype=np.float64)
    if len(q) == 0:
        return np.zeros((0, robot.dof, _COUNT[kind]), dtype=np.float32)
    return _core.node_features_batch(robot, q, q_goal, kind)


def reference_node_features(robot: _core.Robot, q: np.ndarray, q_goal: np.ndarray, kind: str) -> np.ndarray:
    """numpy restatement of SPEC section 4, (N, dof, F) float32; slow, for tests.

    full: x_t (3), x_goal (3), |x_goal - x_t| (3), ||x_goal - x_t|| (1), sin q_t, cos q_t,
    sin q_goal, cos q_goal, |sin q_goal - sin q_t|, |cos q_goal - cos q_t|, with x the joint
    origins (Robot.joint_positions); relaxed: the last six; none: nothing.
    """
    feature_count(kind)
    q = np.atleast_2d(np.asarray(q, dtype=np.float64))
    q_goal = np.broadcast_to(np.atleast_2d(np.asarray(q_goal, dtype=np.float64)), q.shape)
    s, c, sg, cg = np.sin(q), np.cos(q), np.sin(q_goal), np.cos(q_goal)
    angles = np.stack([s, c, sg, cg, np.abs(sg - s), np.abs(cg - c)], axis=-1)
    if kind == "none":
        return np.zeros(q.shape + (0,), dtype=np.float32)
    if kind == "relaxed":
        return angles.astype(np.float32)
    x = robot.joint_positions_batch(q)
    xg = robot.joint_positions_batch(np.ascontiguousarray(q_goal))
    d = xg - x
    full = np.concatenate([x, xg, np.abs(d), np.linalg.norm(d, axis=-1, keepdims=True), angles], axis=-1)
    return full.astype(np.float32)
