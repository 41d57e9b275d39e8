"""One evaluation job, run in a worker process or in the caller's: a few queries of one
(environment, variant), each planned, timed, re-checked and turned into a run record.

A process keeps its suite's scenes, and builds each environment's checker and loads each
model once (:data:`_STATE`); pool workers limit torch to one thread.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from simpnet import _core
from simpnet._provenance import seed_hash
from simpnet.eval.records import COST_DEFINITION, RUN_FORMAT, options_digest
from simpnet.planning import plan
from simpnet.robot_spec import load_robot
from simpnet.scene import Scene

__all__ = ["Job", "init_state", "init_worker", "plan_seed", "run_job", "run_job_in", "swap_state"]


def plan_seed(base: int, suite: str, env: str, query: int, variant: str) -> int:
    """The seed of one plan: a hash of its identity, so it does not depend on scheduling."""
    return seed_hash(base, suite, env, query, variant)


@dataclass
class Job:
    suite: str
    env: str
    variant: str
    planner: str
    time_limit: float
    options: dict[str, Any]
    model: str | None
    model_sha: str | None
    #: (index, start, goal, hard, in_all): in_all is False for a hard query added after the
    #: environment's uniform sample (``QuerySet.n_all``).
    queries: list[tuple[int, list[float], list[float], bool, bool]]
    seed: int
    validate_resolution: float
    budget: str
    checker: str = "spheres"
    #: The neural planners' sampler backend: "native" or "torchscript" (EvalConfig.sampler, with
    #: "auto" resolved for this job's model).
    sampler: str = "native"
    #: The robot (simpnet.robot_spec: a shipped name or an absolute URDF path) and its SRDF.
    robot: str = "ur5e"
    srdf: str = ""


_STATE: dict[str, Any] = {}


def init_worker(scenes: dict[str, dict[str, Any]]) -> None:
    """A pool worker: one thread for torch (set before torch is imported), then the state."""
    os.environ["OMP_NUM_THREADS"] = "1"
    os.environ["MKL_NUM_THREADS"] = "1"
    init_state(scenes)


def init_state(scenes: dict[str, dict[str, Any]]) -> None:
    """Per-process state: the suite's scenes; checkers and samplers are built on first use."""
    _STATE.clear()
    _STATE.update(scenes=scenes, checkers={}, samplers={})


def swap_state(state: dict[str, Any]) -> dict[str, Any]:
    """Replace the per-process state with ``state``; returns the old one (serial runs restore it)."""
    old = dict(_STATE)
    _STATE.clear()
    _STATE.update(state)
    return old


def _checker(env: str, backend: str, robot: str, srdf: str) -> _core.CollisionChecker:
    checkers = _STATE["checkers"]
    key = (env, backend, robot, srdf)
    if key not in checkers:
        checkers[key] = _core.CollisionChecker(load_robot(robot, srdf or None),
                                               Scene.from_dict(_STATE["scenes"][env]), backend)
    return checkers[key]


def _sampler(path: str) -> Any:
    samplers = _STATE["samplers"]
    if path not in samplers:
        from simpnet import neural  # noqa: PLC0415 - TorchSampler imports torch

        samplers[path] = neural.TorchSampler(path, num_threads=1)
    return samplers[path]


def _failed(err: Exception, wall: float, cpu: float) -> dict[str, Any]:
    """The record fields of a plan call that raised (recorded, not raised: one bad run must not
    end the evaluation)."""
    return dict(status="error", error=f"{type(err).__name__}: {err}", planner_success=False,
                cpu_time=time.process_time() - cpu, valid=None, solved=False,
                planning_time=time.perf_counter() - wall, cost=None, cost_definition=COST_DEFINITION, length=None, waypoints=0,
                collision_checks=None, motion_checks=None, stats={}, path=None)


def _outcome(result: Any, checker: _core.CollisionChecker, start: list[float], goal: list[float],
             validate_resolution: float, cpu_time: float) -> dict[str, Any]:
    """The record fields of a plan result; a success counts only if the path joins start and
    goal and passes the evaluator's re-check at ``validate_resolution``."""
    path = np.asarray(result.path, dtype=np.float64)
    valid = None
    if result.success:
        valid = bool(len(path) >= 2 and np.allclose(path[0], start, atol=1e-6)
                     and np.allclose(path[-1], goal, atol=1e-6)
                     and checker.check_path(path, validate_resolution))
    stats = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
             for k, v in dict(result.stats).items()}
    return dict(
        status=result.status, error=None, planner_success=bool(result.success), valid=valid,
        solved=bool(result.success and valid), planning_time=float(result.planning_time),
        cpu_time=cpu_time, cost=float(result.cost) if result.success else None,
        cost_definition=COST_DEFINITION,
        length=float(_core.path_length(path)) if result.success else None,
        waypoints=int(len(path)), collision_checks=stats.get("collision_checks"),
        motion_checks=stats.get("motion_checks"), stats=stats,
        path=path.tolist() if result.success else None)


def run_job(job: Job) -> list[dict[str, Any]]:
    """Plan the job's queries; one record per query, in order."""
    checker = _checker(job.env, job.checker, job.robot, job.srdf)
    # Native: the model file itself (plan loads and caches its .simpnet engine); TorchScript: a
    # TorchSampler this process keeps.
    model = (job.model if job.sampler == "native" else _sampler(job.model)) if job.model else None
    backend = job.sampler if job.model else None
    records = []
    options_sha = options_digest(job.options)
    for index, start, goal, hard, in_all in job.queries:
        seed = plan_seed(job.seed, job.suite, job.env, index, job.variant)
        record: dict[str, Any] = {
            "format": RUN_FORMAT, "suite": job.suite, "environment": job.env, "query": index,
            "hard": hard, "in_all": in_all, "variant": job.variant, "planner": job.planner, "budget": job.budget,
            "time_limit": job.time_limit, "seed": seed, "model": job.model, "model_sha": job.model_sha,
            "options_sha": options_sha,
            "checker": job.checker, "sampler": job.sampler if job.model else None,
        }
        wall = time.perf_counter()
        cpu = time.process_time()  # this process's CPU time: wall >> cpu means CPU contention
        try:
            result = plan(np.asarray(start), np.asarray(goal), checker, planner=job.planner,
                          model=model, backend=backend, time_limit=job.time_limit, seed=seed, **job.options)
        except Exception as err:  # noqa: BLE001 - see _failed
            record.update(_failed(err, wall, cpu))
        else:
            record.update(_outcome(result, checker, start, goal, job.validate_resolution,
                                   time.process_time() - cpu))
        records.append(record)
    return records


def run_job_in(scenes: dict[str, dict[str, Any]], job: Job) -> list[dict[str, Any]]:
    """:func:`run_job` in a process that may not hold these scenes yet (a Ray worker, reused
    across tasks and evaluations)."""
    if _STATE.get("scenes") != scenes:
        init_worker(scenes)
    return run_job(job)
