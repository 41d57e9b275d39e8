"""Problem suites: fixed, saved sets of workspaces and start/goal queries (SPEC.md section 6).

A suite is one JSON file (``suites/<name>.json`` in the repository) holding a list of
:class:`Environment` entries, each a :class:`simpnet.workspaces.QuerySet` (the scene and its
queries, floats stored exactly) plus what the evaluation needs to know about it: which
family's trained model plans there, which planners run there and which paper table it feeds.

Every environment holds a uniform sample of queries (the "all" subset: ``QuerySet.n_all``
of them, 200 in ``paper``) and at least :data:`MIN_HARD` hard ones (the direct segment collides
at :data:`HARD_RESOLUTION`): where the sample holds fewer, the queries the same seeded stream
draws next are added, hard ones only, until there are (``simpnet.workspaces.sample_with_hard``),
so the simple family measures planning too (SPEC.md section 6). Every hard query is solvable:
one that RRTConnect does not solve in :data:`SOLVABLE_RULE`'s iterations is replaced by the next
one drawn (:class:`SolvableRule`; each environment's ``meta["unsolvable_dropped"]`` counts them).

The shipped suites (:data:`SUITE_NAMES`), all built by :func:`make_suites` from seeds alone,
so rebuilding them gives byte-identical files:

* ``paper``: the paper's protocol. Per family a seen workspace (seed 0) and the unseen layout
  the authors used (:data:`simpnet.workspaces.PAPER_UNSEEN_LAYOUT`), 200 queries each, for
  Tables I and II (every planner); plus the complex unseen layout with 4, 5 and 6 obstacles,
  200 queries each, for Table III (the complex-trained SIMPNet only; Table III's 7-obstacle
  column is the ``complex-unseen`` environment).
* ``obstacles``: Table III on its own: the complex unseen layout with 4, 5, 6, 7 obstacles,
  200 queries each (SIMPNet only): the same problems as ``paper``'s Table III environments
  (its 7-obstacle environment is ``paper``'s ``complex-unseen``).
* ``extended``: every seen workspace (seeds 0..9) and ten unseen ones (seeds 1000..1009) of
  both families, 50 queries each (every planner).

Query seeds are hashes of ``(suite, environment)``, independent of the training data's query
seeds (``simpnet.data.collect``), so seen-workspace queries are not training queries.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from simpnet import _core
from simpnet._atomic import atomic_write_text, check_header, read_json
from simpnet._paths import file_name
from simpnet._provenance import seed_hash
from simpnet.workspaces import (PAPER_UNSEEN_LAYOUT, QuerySet, SEEN_SEEDS, generate, generate_layout,
                                sample_with_hard, unseen_seeds)

__all__ = [
    "HARD_RESOLUTION",
    "MIN_HARD",
    "SUITE_FORMAT",
    "SUITE_NAMES",
    "SUITE_VERSION",
    "Environment",
    "SOLVABLE_RULE",
    "SolvableRule",
    "Suite",
    "build_suite",
    "default_suites_dir",
    "extended_environment",
    "load_suite",
    "make_suites",
]

SUITE_FORMAT = "simpnet.suite"
SUITE_VERSION = 1
SUITE_NAMES = ("paper", "obstacles", "extended")
#: Resolution (rad) at which a query's direct segment is checked to mark it "hard".
HARD_RESOLUTION = 0.01
#: Hard queries every environment of a shipped suite holds at least (SPEC.md section 6).
MIN_HARD = 100
#: Table names an environment may feed.
TABLES = ("I", "II", "III")


@dataclass(eq=False)
class Environment:
    """One evaluated workspace of a suite.

    ``name`` is unique in the suite (e.g. ``"complex-unseen"``); ``model_family`` names the
    trained models that plan here (``models/<planner>-<model_family>.pt``); ``planners`` lists
    the variant ids that run here (None: every variant asked for); ``tables`` the paper tables it
    feeds (``"I"``, ``"II"``, ``"III"``).
    """

    name: str
    query_set: QuerySet
    model_family: str
    planners: tuple[str, ...] | None = None
    tables: tuple[str, ...] = ("I", "II")

    @property
    def family(self) -> str:
        return self.query_set.family

    @property
    def seen(self) -> bool:
        return self.query_set.seen

    @property
    def n_objects(self) -> int:
        return int(self.query_set.n_objects) if self.query_set.n_objects is not None else \
            (7 if self.family == "complex" else 4)

    def __len__(self) -> int:
        return len(self.query_set)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "model_family": self.model_family,
                "planners": None if self.planners is None else list(self.planners),
                "tables": list(self.tables), "query_set": self.query_set.to_dict()}

    @classmethod
    def from_dict(cls, data: Any, where: str = "environment") -> "Environment":
        if not isinstance(data, dict):
            raise ValueError(f"{where}: expected a dict, got {type(data).__name__}")
        for key in ("name", "model_family", "query_set"):
            if key not in data:
                raise ValueError(f"{where}['{key}']: missing")
        name = file_name(data["name"], f"{where}['name']")
        if any(c in name for c in " |;"):
            raise ValueError(f"{where}['name']: expected a name without spaces, '|' or ';', got {name!r}")
        file_name(data["model_family"], f"{where}['model_family']")
        planners = data.get("planners")
        if planners is not None and (not isinstance(planners, list)
                                     or not all(isinstance(p, str) for p in planners)):
            raise ValueError(f"{where}['planners']: expected null or a list of variant names")
        tables = data.get("tables", ["I", "II"])
        if not isinstance(tables, list) or not all(t in TABLES for t in tables):
            raise ValueError(f"{where}['tables']: expected a list of {TABLES}, got {tables!r}")
        return cls(name=name, query_set=QuerySet.from_dict(data["query_set"]),
                   model_family=str(data["model_family"]),
                   planners=None if planners is None else tuple(planners), tables=tuple(tables))


@dataclass(eq=False)
class Suite:
    """A named list of :class:`Environment` with a versioned JSON form (``save``/``load``)."""

    name: str
    description: str
    environments: list[Environment]
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        names = [e.name for e in self.environments]
        if len(set(names)) != len(names):
            raise ValueError(f"environments: names must be unique, got {names}")

    def environment(self, name: str) -> Environment:
        for env in self.environments:
            if env.name == name:
                return env
        raise ValueError(f"environment: no {name!r} in suite {self.name!r} "
                         f"(has {', '.join(e.name for e in self.environments)})")

    @property
    def n_queries(self) -> int:
        return sum(len(e) for e in self.environments)

    def subset(self, n_queries: int) -> "Suite":
        """The same suite with the first ``n_queries`` queries of every environment (the
        uniform sample's first ones: no added hard queries unless n_queries reaches them)."""
        if isinstance(n_queries, bool) or not isinstance(n_queries, int) or n_queries < 1:
            raise ValueError(f"n_queries: expected a positive int, got {n_queries!r}")
        envs = []
        for env in self.environments:
            qs = env.query_set
            n_all = None if qs.n_all is None or qs.n_all >= n_queries else qs.n_all
            envs.append(replace(env, query_set=replace(qs, queries=qs.queries[:n_queries],
                                                       hard=qs.hard[:n_queries], n_all=n_all)))
        return Suite(self.name, self.description, envs, dict(self.meta))

    def to_dict(self) -> dict[str, Any]:
        return {"format": SUITE_FORMAT, "version": SUITE_VERSION, "name": self.name,
                "description": self.description, "meta": self.meta,
                "environments": [e.to_dict() for e in self.environments]}

    @classmethod
    def from_dict(cls, data: Any) -> "Suite":
        data = check_header(data, SUITE_FORMAT, SUITE_VERSION)
        envs = data.get("environments")
        if not isinstance(envs, list) or not envs:
            raise ValueError("data['environments']: expected a non-empty list")
        name = file_name(data.get("name"), "data['name']")  # names the run folder
        return cls(name=name, description=str(data.get("description", "")),
                   environments=[Environment.from_dict(e, f"data['environments'][{i}]")
                                 for i, e in enumerate(envs)],
                   meta=dict(data.get("meta") or {}))

    def to_json(self) -> str:
        """Canonical JSON text (what ``save`` writes; also what :func:`suite_digest` hashes)."""
        return json.dumps(self.to_dict(), allow_nan=False, separators=(",", ":")) + "\n"

    def digest(self) -> str:
        """sha256 of :meth:`to_json`: names exactly these problems."""
        return hashlib.sha256(self.to_json().encode()).hexdigest()

    def save(self, path: str | os.PathLike) -> Path:
        path = Path(path)
        atomic_write_text(path, self.to_json())
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Suite":
        return cls.from_dict(read_json(Path(path), "suite", "suite"))


# -- building ------------------------------------------------------------------------------------

def _query_seed(suite: str, env: str) -> int:
    return seed_hash("simpnet.eval", suite, env)


@dataclass(frozen=True)
class SolvableRule:
    """Which hard queries a shipped suite keeps: those OMPL's RRTConnect solves (no
    simplification) within ``max_iterations`` sampled states at ``resolution``, seeded by the
    query itself (:meth:`seed`), so the rule is reproducible and a rebuilt suite byte-identical.

    Why: a valid start or goal can lie in a C-space component the other end cannot reach
    (measured in workspace seed 9: each end of 40 such queries planned to a state of a solvable
    query, one end of each failed; the 12 trapped ends looked at have shoulder_pan between 2.06
    and 3.07 rad, near the +pi bound they cannot pass). Such a query measures nothing: before
    this rule the extended suite held 93 of the 100 hard simple queries and 46 of the 100
    complex ones in seed 9 that no variant solved, RRT* (5 s) included (RRTConnect ran 200,000
    iterations on ten of each without a solution). The cap is well above what solvable queries
    need: over the hard queries of the paper and extended suites as they were (4,786),
    RRTConnect capped at 50,000 iterations failed on exactly those 139 and needed at most 5,319
    iterations on the rest (median environment maximum about 770). An unsolvable query costs
    the cap, about 0.2 s on this machine.
    """

    max_iterations: int = 20_000
    resolution: float = 0.05

    def seed(self, start: np.ndarray, goal: np.ndarray) -> int:
        """RRTConnect's seed for one query: a hash of its values (not of its place in a stream)."""
        return seed_hash("simpnet.eval.solvable", np.asarray([start, goal], dtype=np.float64).tobytes().hex())

    def solves(self, checker: _core.CollisionChecker, start: np.ndarray, goal: np.ndarray) -> bool:
        result = _core.plan_classical(checker, start, goal, planner="rrt-connect", time_limit=600.0,
                                      seed=self.seed(start, goal), resolution=self.resolution,
                                      simplify=False, max_iterations=self.max_iterations, log_level="none")
        return bool(result.success)

    def to_dict(self) -> dict[str, Any]:
        return {"planner": "rrt-connect", "max_iterations": self.max_iterations,
                "resolution": self.resolution, "simplify": False}


#: The rule every shipped suite's queries pass (recorded in the suite's meta).
SOLVABLE_RULE = SolvableRule()


def _query_set(robot: _core.Robot, family: str, seed: int | None, n: int, query_seed: int,
               n_objects: int | None = None, min_hard: int = MIN_HARD) -> QuerySet:
    if seed is None:
        scene = generate_layout(family, PAPER_UNSEEN_LAYOUT, n_objects)
    else:
        scene = generate(family, seed, n_objects)
    checker = _core.CollisionChecker(robot, scene)
    rejected = 0

    def accept(start: np.ndarray, goal: np.ndarray) -> bool:
        nonlocal rejected
        ok = SOLVABLE_RULE.solves(checker, start, goal)
        rejected += not ok
        return ok

    queries, hard, n_all = sample_with_hard(robot, scene, n, min_hard, query_seed, checker=checker,
                                            resolution=HARD_RESOLUTION, accept=accept)
    meta = {"layout": "paper_unseen"} if seed is None else {}
    meta["unsolvable_dropped"] = rejected
    return QuerySet(family=family, seed=seed, scene=scene, queries=queries, hard=hard, robot=robot.name,
                    query_seed=query_seed, resolution=HARD_RESOLUTION, n_objects=n_objects, meta=meta,
                    n_all=n_all if len(queries) > n_all else None)


def _paper_envs(robot: _core.Robot, n: int, obstacle_counts: Sequence[int],
                with_table1: bool, min_hard: int) -> list[Environment]:
    """Query seeds are the paper suite's, so the obstacles suite repeats its Table III problems."""
    envs = []
    if with_table1:
        for family in ("simple", "complex"):
            for seen in (True, False):
                name = f"{family}-{'seen' if seen else 'unseen'}"
                qseed = _query_seed("paper", name)
                envs.append(Environment(name, _query_set(robot, family, 0 if seen else None, n, qseed,
                                                         min_hard=min_hard),
                                        model_family=family, tables=("I", "II") if family != "complex"
                                        or seen else ("I", "II", "III")))
    for k in obstacle_counts:
        if k == 7:  # identical to the paper suite's complex-unseen environment
            qs = _query_set(robot, "complex", None, n, _query_seed("paper", "complex-unseen"),
                            min_hard=min_hard)
        else:
            qs = _query_set(robot, "complex", None, n, _query_seed("paper", f"complex-unseen-{k}obs"), k,
                            min_hard=min_hard)
        envs.append(Environment(f"complex-unseen-{k}obs", qs, model_family="complex",
                                planners=("simpnet",), tables=("III",)))
    return envs


def extended_environment(robot: _core.Robot, family: str, seed: int, n: int = 50,
                         min_hard: int = MIN_HARD) -> Environment:
    """One environment of the ``extended`` suite: workspace ``(family, seed)`` with its queries."""
    env = f"{family}-{'seen' if seed in SEEN_SEEDS else 'unseen'}-s{seed}"
    return Environment(env, _query_set(robot, family, seed, n, _query_seed("extended", env), min_hard=min_hard),
                       model_family=family, tables=("I", "II"))


def build_suite(name: str, *, robot: _core.Robot | None = None, n_queries: int | None = None,
                min_hard: int = MIN_HARD) -> Suite:
    """Build the shipped suite ``name`` (one of :data:`SUITE_NAMES`) from its seeds.

    ``n_queries`` (default 200 per environment, 50 in ``extended``) is the uniform sample per
    environment, ``min_hard`` the hard queries each holds at least (smaller values: toy suites
    for tests; the shipped files use the defaults). RuntimeError when an environment's queries
    hit ``sample_with_hard``'s cap before ``min_hard`` hard ones.
    """
    robot = _core.Robot.ur5e() if robot is None else robot
    n = n_queries if n_queries is not None else (50 if name == "extended" else 200)
    if name == "paper":
        envs = _paper_envs(robot, n, (4, 5, 6), with_table1=True, min_hard=min_hard)
        desc = ("The paper's protocol: per family a seen workspace (seed 0) and the authors' unseen "
                f"layout, {n} queries each (Tables I, II); the complex unseen layout with 4, 5, 6 "
                "obstacles (Table III, SIMPNet only; its 7-obstacle column is complex-unseen).")
    elif name == "obstacles":
        envs = _paper_envs(robot, n, (4, 5, 6, 7), with_table1=False, min_hard=min_hard)
        desc = ("Table III: the complex-trained SIMPNet on the authors' unseen layout with 4, 5, 6, 7 "
                f"obstacles, {n} queries each (7 obstacles = the paper suite's complex-unseen).")
    elif name == "extended":
        envs = [extended_environment(robot, family, seed, n, min_hard)
                for family in ("simple", "complex") for seed in SEEN_SEEDS + unseen_seeds(10)]
        desc = ("Every seen workspace (seeds 0..9) and ten unseen ones (seeds 1000..1009) of both "
                f"families, {n} queries each.")
    else:
        raise ValueError(f"suite: expected one of {SUITE_NAMES} or a suite file, got {name!r}")
    desc += f" Each environment adds hard queries until it holds at least {min_hard}."
    desc += (" Hard queries RRTConnect cannot solve in "
             f"{SOLVABLE_RULE.max_iterations} iterations are replaced by the next ones drawn (SolvableRule).")
    return Suite(name, desc, envs, meta={"robot": robot.name, "hard_resolution": HARD_RESOLUTION,
                                         "min_hard": min_hard, "solvable": SOLVABLE_RULE.to_dict(),
                                         "generator": "simpnet.eval.suites.build_suite"})


def make_suites(out_dir: str | os.PathLike = "suites", *, names: Sequence[str] = SUITE_NAMES) -> list[Path]:
    """Build the shipped suites and write them to ``out_dir/<name>.json``; returns the paths.

    Deterministic: every layout and query comes from fixed seeds, so rerunning writes the same
    bytes (the files in the repository's ``suites/`` were written by this function). Takes a few
    seconds (sampling ~3,600 queries).
    """
    out = Path(out_dir)
    return [build_suite(name).save(out / f"{name}.json") for name in names]


def default_suites_dir() -> Path | None:
    """The repository's ``suites/`` folder when this package runs from a source checkout."""
    here = Path(__file__).resolve()
    for parent in here.parents:
        candidate = parent / "suites"
        if (candidate / "paper.json").is_file() and (parent / "pyproject.toml").is_file():
            return candidate
    return None


def load_suite(suite: str | os.PathLike, suites_dir: str | os.PathLike | None = None, *,
               robot: _core.Robot | None = None) -> Suite:
    """A suite by file path or by name.

    A name (:data:`SUITE_NAMES`) is looked up as ``<suites_dir>/<name>.json``, then
    ``./suites/<name>.json``, then the source checkout's ``suites/``; when no file is found the
    suite is built from its seeds (:func:`build_suite`), which gives the same problems. With a
    ``robot`` other than the UR5e (the suite files' robot) a name is built for that robot
    (same workspaces and query seeds, queries sampled for it) and named ``<name>-<robot>``.
    """
    text = os.fspath(suite)
    if text.endswith(".json") or os.sep in text:
        return Suite.load(text)
    if text not in SUITE_NAMES:
        raise ValueError(f"suite: expected one of {SUITE_NAMES} or a path to a suite .json, got {text!r}")
    if robot is not None and robot.name != "ur5e":
        built = build_suite(text, robot=robot)
        built.name = f"{text}-{robot.name}"
        return built
    dirs = [Path(suites_dir)] if suites_dir is not None else []
    dirs.append(Path("suites"))
    repo = default_suites_dir()
    if repo is not None:
        dirs.append(repo)
    for d in dirs:
        if (d / f"{text}.json").is_file():
            return Suite.load(d / f"{text}.json")
    return build_suite(text)
