"""Time-optimal trajectories on a planned path: ``result.trajectory(max_velocity, max_acceleration)``.

The checked path is the polyline of straight joint-space segments between the waypoints: the
only motion the collision checker vouched for. A trajectory that stays on it exactly must stop
at every corner (the direction changes there, and a finite acceleration cannot turn a moving
state), so the time-optimal trajectory on the path is, per segment, the fastest rest-to-rest
motion along that segment under the per-joint limits. Each segment is computed with Ruckig
(PyPI ``ruckig``, the community version) with phase synchronisation, which for a rest-to-rest
motion makes every joint follow the same normalised profile: a straight line in joint space,
time-optimal under the velocity and acceleration limits (jerk unlimited: Ruckig's second-order
profiles; pass ``max_jerk`` to limit it). The samples are checked to lie on their segment.

Why Ruckig and not TOPP-RA (both install as wheels: ruckig 0.19.4 and toppra 0.6.10 have
cp311 manylinux wheels): TOPP-RA parameterises a smooth path, so it would spline through the
waypoints and leave the checked segments (or need a path derivative that jumps at the
corners); on straight segments between rests Ruckig gives exactly the time-optimal profile,
with an optional jerk limit, and has no dependencies.

Limits: ``max_velocity`` defaults to the URDF's joint velocity limits (``robot.max_velocity``,
carried by the result); ``max_acceleration`` defaults to ``DEFAULT_ACCELERATION_FACTOR`` (2.0)
times the velocity limit per second (URDF has no acceleration limits: a joint reaches its top
speed in 0.5 s). Scalars apply to every joint.
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from simpnet import _core

__all__ = ["DEFAULT_ACCELERATION_FACTOR", "Trajectory", "time_parameterize"]

#: max_acceleration default = this x max_velocity (per second).
DEFAULT_ACCELERATION_FACTOR = 2.0


@dataclass(frozen=True)
class Trajectory:
    """Samples of a time-parameterized path: ``t`` (N,) seconds from 0, ``q``, ``qd``, ``qdd``
    (N, dof) positions, velocities and accelerations. Every waypoint of the path is a sample
    (at rest); between them samples are ``dt`` apart."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    max_velocity: np.ndarray
    max_acceleration: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0

    def save_csv(self, path: str | os.PathLike, joint_names: Sequence[str] | None = None) -> Path:
        """Write ``t, q..., qd..., qdd...`` columns (a header row names them); returns the path."""
        dof = self.q.shape[1]
        names = list(joint_names) if joint_names is not None else [f"j{i}" for i in range(dof)]
        if len(names) != dof:
            raise ValueError(f"joint_names: expected {dof} names, got {len(names)}")
        path = Path(path)
        with path.open("w", newline="", encoding="utf-8") as f:
            writer = csv.writer(f)
            writer.writerow(["t"] + [f"q_{n}" for n in names] + [f"qd_{n}" for n in names]
                            + [f"qdd_{n}" for n in names])
            for row in np.column_stack([self.t, self.q, self.qd, self.qdd]):
                writer.writerow([repr(float(v)) for v in row])
        return path

    @classmethod
    def load_csv(cls, path: str | os.PathLike) -> tuple["Trajectory", list[str]]:
        """Read what :meth:`save_csv` wrote: the trajectory (limits unknown: NaN) and the joint
        names of its header. ValueError naming the file when it is not such a CSV."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"file: no trajectory file at '{path}'")
        with path.open(newline="", encoding="utf-8") as f:
            header = next(csv.reader(f), [])
        dof, extra = divmod(len(header) - 1, 3)
        names = [h[2:] for h in header[1:1 + dof]]
        expected = ["t"] + [f"q_{n}" for n in names] + [f"qd_{n}" for n in names] + [f"qdd_{n}" for n in names]
        if dof < 1 or extra or header != expected:
            raise ValueError(f"file: '{path}' is not a trajectory CSV (expected a header t, q_..., qd_..., "
                             f"qdd_... as simpnet plan --trajectory writes), got {header[:4]}...")
        try:
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        except ValueError as err:
            raise ValueError(f"file: '{path}' holds a non-numeric row ({err})") from None
        if data.shape[1] != 1 + 3 * dof or len(data) < 1 or not np.all(np.isfinite(data)):
            raise ValueError(f"file: '{path}' rows must hold {1 + 3 * dof} finite numbers")
        unknown = np.full(dof, np.nan)
        return cls(data[:, 0], data[:, 1:1 + dof], data[:, 1 + dof:1 + 2 * dof], data[:, 1 + 2 * dof:],
                   unknown, unknown.copy()), names


def _limits(value: Any, dof: int, name: str) -> np.ndarray:
    try:
        v = np.broadcast_to(np.asarray(value, dtype=float), (dof,)).copy()
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number or {dof} numbers, got {value!r}") from None
    if not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise ValueError(f"{name}: expected finite values > 0 per joint, got {v.tolist()}")
    return v


def time_parameterize(path: Any, max_velocity: Any, max_acceleration: Any, *, dt: float = 0.01,
                      max_jerk: Any = None) -> Trajectory:
    """The time-optimal trajectory along the straight segments of ``path`` (N, dof), at rest at
    every waypoint (module docstring). ``max_velocity``, ``max_acceleration`` (and ``max_jerk``,
    None = unlimited): a number or (dof,) per joint, > 0. ``dt``: sampling period (s)."""
    from ruckig import InputParameter, Result, Ruckig, Synchronization  # noqa: PLC0415
    from ruckig import Trajectory as RuckigTrajectory  # noqa: PLC0415

    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or len(path) < 1 or not np.all(np.isfinite(path)):
        raise ValueError(f"path: expected an (N, dof) array of finite values, N >= 1, got shape {path.shape}")
    if not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt: expected a number > 0 (s), got {dt!r}")
    dof = path.shape[1]
    v_max = _limits(max_velocity, dof, "max_velocity")
    a_max = _limits(max_acceleration, dof, "max_acceleration")
    j_max = np.full(dof, np.inf) if max_jerk is None else _limits(max_jerk, dof, "max_jerk")
    ts, qs, qds, qdds = [np.zeros(1)], [path[:1]], [np.zeros((1, dof))], [np.zeros((1, dof))]
    t0 = 0.0
    for a, b in zip(path[:-1], path[1:]):
        delta = b - a
        if not np.any(delta):
            continue
        inp = InputParameter(dof)
        inp.current_position, inp.target_position = a.tolist(), b.tolist()
        inp.current_velocity = inp.current_acceleration = [0.0] * dof
        inp.target_velocity = inp.target_acceleration = [0.0] * dof
        inp.max_velocity, inp.max_acceleration = v_max.tolist(), a_max.tolist()
        inp.max_jerk = j_max.tolist()
        inp.synchronization = Synchronization.Phase
        segment = RuckigTrajectory(dof)
        status = Ruckig(dof).calculate(inp, segment)
        if status not in (Result.Working, Result.Finished):
            raise ValueError(f"path: Ruckig could not time the segment {a.tolist()} -> {b.tolist()} "
                             f"({status})")
        duration = segment.duration
        local = np.append(np.arange(dt, duration, dt), duration)
        states = [segment.at_time(float(t)) for t in local]
        q = np.array([s[0] for s in states])
        qd = np.array([s[1] for s in states])
        qdd = np.array([s[2] for s in states])
        q[-1], qd[-1], qdd[-1] = b, 0.0, 0.0  # the waypoint itself, at rest
        # Phase synchronisation keeps every sample on the segment; check rather than trust it.
        s = (q - a) @ delta / (delta @ delta)
        off = np.abs(q - (a + np.outer(s, delta))).max()
        if off > 1e-9 * max(1.0, float(np.abs(delta).max())) or s.min() < -1e-9 or s.max() > 1 + 1e-9:
            raise RuntimeError(f"trajectory left the segment {a.tolist()} -> {b.tolist()} by {off:.3g}")
        ts.append(t0 + local)
        qs.append(q)
        qds.append(qd)
        qdds.append(qdd)
        t0 += duration
    return Trajectory(np.concatenate(ts), np.vstack(qs), np.vstack(qds), np.vstack(qdds), v_max, a_max)


def _result_trajectory(self: _core.PlanResult, max_velocity: Any = None, max_acceleration: Any = None,
                       *, dt: float = 0.01, max_jerk: Any = None) -> Trajectory:
    """The time-optimal trajectory along this result's path (``simpnet.trajectory``): at rest at
    every waypoint, limits per joint (a number or (dof,)); ``max_velocity`` defaults to the
    robot's URDF velocity limits, ``max_acceleration`` to 2.0 x the velocity limit per second.
    ValueError for an unsolved result or a joint without a URDF velocity limit and none given."""
    if not self.success:
        raise ValueError(f"result: no path to time (status {self.status!r}); expected a solved result")
    if max_velocity is None:
        max_velocity = self.max_velocity
        if not np.all(np.isfinite(max_velocity)):
            missing = np.flatnonzero(~np.isfinite(max_velocity)).tolist()
            raise ValueError(f"max_velocity: the URDF gives joints {missing} (indices) no velocity "
                             "limit; pass max_velocity")
    max_velocity = _limits(max_velocity, self.path.shape[1], "max_velocity")
    if max_acceleration is None:
        max_acceleration = DEFAULT_ACCELERATION_FACTOR * max_velocity
    return time_parameterize(self.path, max_velocity, max_acceleration, dt=dt, max_jerk=max_jerk)


_core.PlanResult.trajectory = _result_trajectory
