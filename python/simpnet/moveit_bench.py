"""``simpnet bench --moveit DIR``: plan a folder of MoveIt problems, write an OMPL benchmark log.

The folder holds ``moveit_msgs/PlanningScene`` and ``moveit_msgs/MotionPlanRequest`` YAML files
(``simpnet.io``), paired by the number in their names: ``scene0001.yaml`` with
``request0001.yaml`` (``scene_0001.yaml``, ``request-0001.yml`` and other numbers of digits
too; the pattern is ``(scene|request)[_-]?<digits>.y(a)ml``). Other files are not read (e.g.
MotionBenchMaker's ``scene_sensed0001.yaml`` octomap scenes); a number with only one of the two
files is an error naming it. Every planner plans every problem (``seed`` = problem index), the
solved paths are re-checked at ``validate_resolution``, and one OMPL benchmark log is written
(``simpnet.eval.ompl_log``: one experiment named after the folder, one environment per problem,
the planners as OMPL planners), which ``ompl_benchmark_statistics.py`` turns into Planner Arena's
database.
"""

from __future__ import annotations

import platform
import re
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Sequence

from simpnet import _core, planners as registry
from simpnet.eval import ompl_log
from simpnet.io import load_moveit_request, load_moveit_scene
from simpnet.planning import plan
from simpnet.queries import is_hard
from simpnet.scene import box_rows

__all__ = ["moveit_problems", "run_moveit_bench"]

_NAME = re.compile(r"^(scene|request)[_-]?(\d+)\.ya?ml$")


def moveit_problems(directory: str | Path) -> list[tuple[str, Path, Path]]:
    """(number, scene file, request file) for every pair in ``directory``, by number."""
    directory = Path(directory)
    if not directory.is_dir():
        raise FileNotFoundError(f"--moveit: no such folder: {str(directory)!r}")
    found: dict[str, dict[str, Path]] = {}
    for path in sorted(directory.iterdir()):
        m = _NAME.match(path.name)
        if m and path.is_file():
            slot = found.setdefault(str(int(m.group(2))), {})
            if m.group(1) in slot:
                raise ValueError(f"--moveit: two {m.group(1)} files for problem {m.group(2)}: "
                                 f"{slot[m.group(1)].name}, {path.name}")
            slot[m.group(1)] = path
    problems = []
    for number, files in sorted(found.items(), key=lambda kv: int(kv[0])):
        for kind, other in (("scene", "request"), ("request", "scene")):
            if kind in files and other not in files:
                raise ValueError(f"--moveit: {files[kind].name} has no {other} file (expected "
                                 f"{other}{number.zfill(4)}.yaml or the same number)")
        problems.append((number, files["scene"], files["request"]))
    if not problems:
        raise ValueError(f"--moveit: no scene/request pairs in {str(directory)!r} (expected "
                         "scene0001.yaml with request0001.yaml, ...)")
    return problems


def run_moveit_bench(directory: str | Path, planners: Sequence[str], robot: _core.Robot, *,
                     out: str | Path, time_limit: float = 5.0, resolution: float = 0.05,
                     validate_resolution: float = 0.01, planning_frame: str | None = None,
                     backend: str = "fcl") -> list[dict[str, Any]]:
    """Plan every problem of ``directory`` with every planner; write the OMPL log to ``out``.
    ``backend``: the collision checker's ("spheres", "cover" or "fcl"). Returns the run records (one per
    planner and problem)."""
    neural = [name for name in planners if registry.spec(name).neural]  # unknown: ValueError
    problems = moveit_problems(directory)
    # Every problem loads, and a neural planner can read every scene, before any planning: a bad
    # file fails the run at once instead of after the problems before it.
    loaded = []
    for number, scene_file, request_file in problems:
        scene = load_moveit_scene(scene_file, planning_frame=planning_frame or robot.base_link)
        if neural:
            box_rows(scene, argument=f"--moveit {scene_file.name}",
                     hint=f"; the neural planners ({', '.join(neural)}) read no other shape: bench "
                          "this folder with classical planners only")
        loaded.append((number, scene, load_moveit_request(request_file, robot)))
    began = time.perf_counter()
    started = datetime.now(timezone.utc).isoformat(timespec="seconds")
    records: list[dict[str, Any]] = []
    for number, scene, (start, goal) in loaded:
        checker = _core.CollisionChecker(robot, scene, backend)
        hard = is_hard(checker, start, goal, resolution)
        for index, name in enumerate(planners):
            r = plan(start, goal, checker, name, time_limit=time_limit, seed=int(number),
                     resolution=resolution)
            valid = bool(r.success and checker.check_path(r.path, validate_resolution))
            records.append({"variant": name, "environment": f"problem{number}", "query": int(number),
                            "planning_time": r.planning_time, "status": r.status,
                            "planner_success": r.success, "valid": valid, "solved": valid,
                            "cost": r.cost if r.success else None, "waypoints": len(r.path),
                            "collision_checks": r.stats.get("collision_checks"),
                            "motion_checks": r.stats.get("motion_checks"),
                            "time_limit": time_limit, "hard": hard})
    settings = {name: {"planner VARCHAR": name, "checker VARCHAR": backend, "plan_resolution REAL": resolution,
                       "validate_resolution REAL": validate_resolution} for name in planners}
    ompl_log.write_log(out, Path(directory).resolve().name, records, variants=list(planners),
                       environments=[f"problem{n}" for n, _, _ in problems], settings=settings,
                       setup=f"robot {robot.name} ({robot.urdf_path or 'from a string'}), "
                             f"{len(problems)} MoveIt problems from {Path(directory).resolve()}",
                       host=platform.node(), cpu=platform.processor() or platform.machine(),
                       date=started, total_time=time.perf_counter() - began,
                       version=_core.__version__)
    return records
