"""Which robot a command plans, collects or trains for: the ``--robot URDF [--srdf F]`` options
of the CLI, ``CollectConfig.robot``, ``DataConfig.robot``, and the robot record a data set and a
model carry.

A robot spec is a shipped robot's name (:data:`SHIPPED_ROBOTS`: ``"ur5e"``, the default, and
``"panda"``, both in ``simpnet/robots/``) or a URDF file path; an optional SRDF path gives its
self-collision pairs. A *robot record* says which robot data or a model belongs to: its name,
joint count and names, and the sha256 of its URDF file's bytes (the kinematics the network
learned), plus the spec it was loaded from. A model trained on one robot is refused on another
(simpnet.neural.plan_neural compares the name, the joint count and, when both are known, the
URDF hash).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping

from simpnet import _core
from simpnet._provenance import sha256_file

__all__ = ["DEFAULT_ROBOT", "SHIPPED_ROBOTS", "check_robot", "load_robot", "resolve_spec",
           "robot_record", "shipped_urdf", "spec_of", "urdf_file", "urdf_sha256"]

#: The robot every command uses unless told otherwise.
DEFAULT_ROBOT = "ur5e"
#: Robots shipped as URDF files in simpnet/robots/, by name.
SHIPPED_ROBOTS = ("ur5e", "panda")


def shipped_urdf(name: str) -> Path:
    """The URDF file of shipped robot ``name`` (one of :data:`SHIPPED_ROBOTS`)."""
    if name not in SHIPPED_ROBOTS:
        raise ValueError(f"robot: expected one of {SHIPPED_ROBOTS} or a URDF file, got {name!r}")
    return Path(__file__).resolve().parent / "robots" / f"{name}.urdf"


def resolve_spec(spec: str | os.PathLike | None, argument: str = "robot") -> str:
    """The canonical spec: :data:`DEFAULT_ROBOT` for None or "", a shipped name as it is, a URDF
    path made absolute (so worker processes and later runs find the same file).
    FileNotFoundError naming ``argument`` when neither."""
    if spec is None or str(spec) == "":
        return DEFAULT_ROBOT
    text = str(spec)
    if text in SHIPPED_ROBOTS:
        return text
    path = Path(text)
    if not path.is_file():
        raise FileNotFoundError(f"{argument}: expected a shipped robot {SHIPPED_ROBOTS} or a URDF "
                                f"file, no such file {text!r}")
    return str(path.resolve())


def urdf_file(spec: str | os.PathLike | None) -> Path:
    """The URDF file of a robot spec (a shipped robot's file, or the path itself)."""
    spec = resolve_spec(spec)
    return shipped_urdf(spec) if spec in SHIPPED_ROBOTS else Path(spec)


def load_robot(spec: str | os.PathLike | None = None, srdf: str | os.PathLike | None = None,
               argument: str = "robot") -> _core.Robot:
    """The robot of ``spec`` (see :func:`resolve_spec`; None = the UR5e) with the SRDF ``srdf``
    (a path; None or "" = none, the computed self-collision pairs)."""
    spec = resolve_spec(spec, argument)
    srdf = str(srdf) if srdf else None
    if srdf is not None and not Path(srdf).is_file():
        raise FileNotFoundError(f"srdf: no such file {srdf!r}")
    if spec == DEFAULT_ROBOT and srdf is None:
        return _core.Robot.ur5e()
    return _core.Robot.from_urdf(str(urdf_file(spec)), srdf=srdf)


_SHA_CACHE: dict[tuple[str, int, int], str] = {}


def urdf_sha256(robot: _core.Robot) -> str:
    """Hex sha256 of the URDF file ``robot`` was loaded from ("" for a robot made from a string)."""
    if not robot.urdf_path:
        return ""
    path = Path(robot.urdf_path)
    st = path.stat()
    key = (str(path), st.st_mtime_ns, st.st_size)
    if key not in _SHA_CACHE:
        _SHA_CACHE[key] = sha256_file(path)
    return _SHA_CACHE[key]


def spec_of(robot: _core.Robot) -> str:
    """The spec that loads ``robot`` again: a shipped robot's name when its URDF file has the
    bytes of that robot's shipped file, else its URDF path ("" for a robot from a string)."""
    sha = urdf_sha256(robot)
    if sha and robot.name in SHIPPED_ROBOTS and sha == sha256_file(shipped_urdf(robot.name)):
        return robot.name
    return robot.urdf_path


def robot_record(robot: _core.Robot, spec: str | os.PathLike | None = None,
                 srdf: str | os.PathLike | None = None) -> dict[str, Any]:
    """What data and models record about their robot: name, dof, joint_names, urdf_sha256, and
    the spec it was loaded from (default :func:`spec_of`) and SRDF path ("" when none)."""
    spec = resolve_spec(spec) if spec else spec_of(robot)
    return {"name": robot.name, "dof": robot.dof, "joint_names": list(robot.joint_names),
            "urdf_sha256": urdf_sha256(robot), "spec": spec,
            "srdf": str(Path(srdf).resolve()) if srdf else ""}


def check_robot(record: Mapping[str, Any], robot: _core.Robot, what: str, *,
                verb: str = "trained for", other: str = "the checker's robot") -> None:
    """ValueError when ``robot`` is not the robot of ``record`` (a robot record, or a mapping
    with some of its keys: a model's metadata). Compared where ``record`` has them: the name,
    the joint count, the joint names and the URDF sha256 (that one only when ``robot`` comes
    from a file). The message names both robots, then each difference::

        model m.pt: trained for robot 'panda', the checker's robot is 'ur5e'; trained for 7 joints, the robot has 6
    """
    name, dof = record.get("name") or "", record.get("dof")
    names, sha = record.get("joint_names"), record.get("urdf_sha256") or ""
    differences = []
    if dof not in (None, robot.dof):
        differences.append(f"{verb} {dof} joints, the robot has {robot.dof}")
    elif names and list(names) != list(robot.joint_names):
        differences.append(f"{verb} joints {list(names)}, the robot has {list(robot.joint_names)}")
    # The hash is read only when the record has one (plan_neural checks before every plan).
    mine = urdf_sha256(robot) if sha and not differences and name in ("", robot.name) else ""
    if mine and sha != mine:
        differences.append(f"{verb} the URDF with sha256 {sha[:12]}..., the robot's URDF "
                           f"{robot.urdf_path!r} has {mine[:12]}...")
    if differences or (name and name != robot.name):
        raise ValueError("; ".join([f"{what}: {verb} robot {name or '?'!r}, {other} is {robot.name!r}",
                                    *differences]))
