"""``simpnet collect``: the paper's training data from an OMPL oracle (SPEC section 3).

Per family, each workspace seed gets ``paths_per_workspace`` oracle paths, split into shards of
``shard_size``. A shard is a pure function of (settings, family, workspace seed, shard index):
its queries come from :func:`simpnet.workspaces.sample_queries` with a seed derived from those,
and each oracle run is seeded and ended by an iteration budget (a wall-clock cap only guards
against runaway runs), so an interrupted collection, rerun with the same command, skips the
shards already on disk and produces the same files as one uninterrupted run.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import shlex
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from simpnet import _core, _pool, robot_spec, workspaces
from simpnet._provenance import seed_hash, sha256_file
from simpnet._validate import _collision_backend
from simpnet.data import shards as shard_io
from simpnet.data.dagger import Learner, LearnerConfig

FORMAT = "simpnet.dataset"


@dataclass(frozen=True)
class OracleConfig:
    """The oracle: an OMPL planner run per query, then path simplification."""
    planner: str = "rrt-star"
    #: Iterations per query: a run stops after min_iterations once it has a solution, else
    #: goes on to max_iterations. Iterations, not seconds, end it, so runs are reproducible.
    min_iterations: int = 1000
    max_iterations: int = 20000
    #: Wall-clock cap per query (s): a guard only; a run that hits it is not reproducible.
    time_limit: float = 5.0
    simplify: bool = True
    resolution: float = 0.05
    range: float = 0.0
    #: Collision backend ("spheres" or "fcl": the same verdicts, spheres several times faster; "cover":
    #: the spheres alone, conservative, its data paths valid under FCL too).
    checker: str = "spheres"


@dataclass(frozen=True)
class CollectConfig:
    families: tuple[str, ...] = ("simple", "complex")
    workspace_seeds: tuple[int, ...] = workspaces.SEEN_SEEDS
    paths_per_workspace: int = 1000
    shard_size: int = 50
    seed: int = 0
    oracle: OracleConfig = field(default_factory=OracleConfig)
    #: The robot (simpnet.robot_spec): "ur5e", another shipped name, or a URDF path (made
    #: absolute); ``srdf`` an SRDF path or "" (its self-collision pairs computed instead).
    robot: str = robot_spec.DEFAULT_ROBOT
    srdf: str = ""
    #: DAgger (simpnet.data.dagger): with a model, ``paths_per_workspace`` counts the queries
    #: the model plans, and a shard keeps the oracle's paths of the queries the model failed.
    learner: LearnerConfig = field(default_factory=LearnerConfig)

    def __post_init__(self) -> None:
        object.__setattr__(self, "robot", robot_spec.resolve_spec(self.robot, "robot"))
        if self.srdf:
            if not Path(self.srdf).is_file():
                raise FileNotFoundError(f"srdf: no such file {self.srdf!r}")
            object.__setattr__(self, "srdf", str(Path(self.srdf).resolve()))
        for fam in self.families:
            if fam not in workspaces.FAMILIES:
                raise ValueError(f"families: expected names from {workspaces.FAMILIES}, got {fam!r}")
        if not self.families or not self.workspace_seeds:
            raise ValueError("families, workspace_seeds: expected at least one of each")
        unseen = [s for s in self.workspace_seeds if not workspaces.is_seen(s)]
        if unseen:
            raise ValueError(f"workspace_seeds: expected training workspaces, seeds "
                             f"0..{workspaces.UNSEEN_START - 1}; {unseen} would be unseen test workspaces")
        if self.paths_per_workspace < 1 or self.shard_size < 1:
            raise ValueError("paths_per_workspace, shard_size: expected >= 1")
        if self.oracle.planner not in ("rrt-connect", "rrt-star", "informed-rrt-star", "bit-star"):
            raise ValueError(f"oracle.planner: unknown planner {self.oracle.planner!r}")
        if not (1 <= self.oracle.min_iterations <= self.oracle.max_iterations) or not self.oracle.time_limit > 0:
            raise ValueError("oracle: expected 1 <= min_iterations <= max_iterations and time_limit > 0")
        _collision_backend(self.oracle.checker, "oracle.checker")

    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        d["families"], d["workspace_seeds"] = list(self.families), list(self.workspace_seeds)
        # The UR5e without an SRDF is left out, so its data sets keep the digest they had
        # before the robot was a setting (and resume as they did).
        for key, default in (("robot", robot_spec.DEFAULT_ROBOT), ("srdf", "")):
            if d[key] == default:
                del d[key]
        if not self.learner.model:  # plain collections keep their digest
            del d["learner"]
        else:
            d["learner"] = self.learner.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "CollectConfig":
        d = dict(d)
        d["oracle"] = OracleConfig(**d.get("oracle", {}))
        d["learner"] = LearnerConfig(**d.get("learner", {}))
        d["families"] = tuple(d["families"])
        d["workspace_seeds"] = tuple(int(s) for s in d["workspace_seeds"])
        return cls(**d)

    def digest(self) -> str:
        d = self.to_dict()
        if "robot" in d or "srdf" in d:  # the files' contents, not only their paths
            d["robot_sha256"] = sha256_file(robot_spec.urdf_file(self.robot))
            d["srdf_sha256"] = sha256_file(self.srdf) if self.srdf else ""
        if self.learner.model:
            d["learner"] = self.learner.digest_fields()
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]

    def load_robot(self) -> _core.Robot:
        return robot_spec.load_robot(self.robot, self.srdf or None)

    def command(self, out: str | Path) -> str:
        """The ``simpnet collect`` command line that collects these settings into ``out``: the
        flags whose values are not the defaults. A setting the command line cannot express
        (workspace seeds other than 0..n-1, the oracle's resolution or range) is an error,
        not a shorter command that would collect other data."""
        default, oracle_default = CollectConfig(), OracleConfig()
        n = len(self.workspace_seeds)
        if self.workspace_seeds != tuple(range(n)):
            raise ValueError(f"workspace_seeds: simpnet collect takes seeds 0..n-1, not {list(self.workspace_seeds)}")
        for name in ("resolution", "range"):
            if getattr(self.oracle, name) != getattr(oracle_default, name):
                raise ValueError(f"oracle.{name}: simpnet collect has no flag for {getattr(self.oracle, name)!r}")
        args = ["simpnet", "collect", "--out", str(out)]
        if self.families != default.families:
            args += [a for fam in self.families for a in ("--family", fam)]
        flags = [("--workspaces", n, len(default.workspace_seeds)),
                 ("--paths", self.paths_per_workspace, default.paths_per_workspace),
                 ("--shard-size", self.shard_size, default.shard_size), ("--seed", self.seed, default.seed),
                 *((f"--{name.replace('_', '-')}", getattr(self.oracle, name), getattr(oracle_default, name))
                   for name in ("planner", "min_iterations", "max_iterations", "time_limit", "checker"))]
        args += [a for flag, value, usual in flags if value != usual for a in (flag, str(value))]
        if not self.oracle.simplify:
            args.append("--no-simplify")
        if self.robot != default.robot:
            args += ["--robot", self.robot]
        if self.srdf:
            args += ["--srdf", self.srdf]
        if self.learner.model:
            args += ["--learner", self.learner.model]
            if self.learner.time_limit != LearnerConfig().time_limit:
                args += ["--learner-time-limit", str(self.learner.time_limit)]
            if self.learner.anytime:
                args.append("--learner-anytime")
            if not self.learner.encoder_dropout:
                args.append("--learner-no-encoder-dropout")
        return shlex.join(args)


@dataclass(frozen=True)
class ShardSpec:
    family: str
    workspace_seed: int
    index: int
    n_paths: int

    @property
    def file(self) -> str:
        return shard_io.shard_name(self.family, self.workspace_seed, self.index)


def plan_shards(config: CollectConfig) -> list[ShardSpec]:
    specs = []
    for family in config.families:
        for ws in config.workspace_seeds:
            full, rest = divmod(config.paths_per_workspace, config.shard_size)
            sizes = [config.shard_size] * full + ([rest] if rest else [])
            specs += [ShardSpec(family, ws, k, n) for k, n in enumerate(sizes)]
    return specs


def _query_seed(config: CollectConfig, spec: ShardSpec) -> int:
    if config.learner.model:  # a stream of its own: not the queries of a base data set's seed
        return seed_hash(config.seed, "learner", spec.family, spec.workspace_seed, spec.index)
    return seed_hash(config.seed, spec.family, spec.workspace_seed, spec.index)


def run_shard(config: CollectConfig, spec: ShardSpec, out: Path,
              progress: Callable[[int], None] | None = None) -> dict[str, Any]:
    """Collect one shard and write it; returns its manifest entry."""
    robot = config.load_robot()
    scene = workspaces.generate(spec.family, spec.workspace_seed)
    oracle = config.oracle
    checker = _core.CollisionChecker(robot, scene, oracle.checker)
    qseed = _query_seed(config, spec)
    learner = Learner(config.learner, checker, scene) if config.learner.model else None
    paths, queries, attempted, learner_failures = [], [], 0, 0

    def done() -> bool:  # n_paths counts oracle paths, or with a learner the queries it plans
        return (attempted if learner else len(paths)) == spec.n_paths

    # Failed oracle queries are replaced by the next candidates of the same seeded stream.
    n_candidates = spec.n_paths
    while not done():
        n_candidates *= 2
        candidates = workspaces.sample_queries(robot, scene, n_candidates, qseed, checker=checker)
        for start, goal in candidates[attempted:]:
            seed = (qseed + attempted) % 2**32
            attempted += 1
            if learner is None or not learner.solves(start, goal, seed):
                learner_failures += learner is not None
                result = _core.plan_classical(
                    checker, start, goal, planner=oracle.planner, time_limit=oracle.time_limit,
                    seed=seed, resolution=oracle.resolution, simplify=oracle.simplify,
                    range=oracle.range, max_iterations=oracle.max_iterations,
                    min_iterations=oracle.min_iterations)
                if result.success:
                    paths.append(result.path)
                    queries.append((start, goal))
                    if progress and not learner:
                        progress(1)
            if progress and learner:
                progress(1)
            if done():
                break
        if attempted > 20 * spec.n_paths + 100:
            raise RuntimeError(f"shard {spec.file}: the oracle solved only {len(paths)} of "
                               f"{attempted} queries; raise oracle.max_iterations")
    meta = {"family": spec.family, "workspace_seed": spec.workspace_seed, "index": spec.index,
            "config_digest": config.digest(), "robot": robot.name}
    if learner:
        meta["learner_failures"] = learner_failures
    sha = shard_io.write_shard(out / "shards" / spec.file, paths=paths,
                               queries=np.asarray(queries).reshape(-1, 2, robot.dof), attempted=attempted,
                               boxes=workspaces.network_boxes(scene),
                               scene_json=json.dumps(scene.to_dict()), meta=meta)
    return _entry(spec, paths, attempted, meta, sha)


def _entry(spec: ShardSpec, paths: list[np.ndarray], attempted: int, meta: dict[str, Any],
           sha: str) -> dict[str, Any]:
    """A shard's manifest entry; a learner shard's also counts the model's failures."""
    entry = {"file": spec.file, "family": spec.family, "workspace_seed": spec.workspace_seed,
             "index": spec.index, "paths": len(paths), "attempted": attempted,
             "waypoints": int(sum(len(p) for p in paths)), "sha256": sha}
    if "learner_failures" in meta:
        entry["learner_failures"] = int(meta["learner_failures"])
    return entry


def _existing_entry(config: CollectConfig, spec: ShardSpec, out: Path) -> dict[str, Any] | None:
    """The manifest entry of a finished shard already on disk, or None (missing, stale, corrupt)."""
    path = out / "shards" / spec.file
    if not path.is_file():
        return None
    try:
        shard = shard_io.read_shard(path)
    except ValueError:
        return None
    finished = shard.attempted if config.learner.model else len(shard.paths)
    if shard.meta.get("config_digest") != config.digest() or finished != spec.n_paths:
        return None
    return _entry(spec, shard.paths, shard.attempted, shard.meta, sha256_file(path))


def _worker(args: tuple[dict[str, Any], ShardSpec, str]) -> dict[str, Any]:
    config_dict, spec, out = args
    return run_shard(CollectConfig.from_dict(config_dict), spec, Path(out))


def _results(jobs: list[tuple[dict[str, Any], ShardSpec, str]], workers: int,
             backend: str) -> Iterable[dict[str, Any]]:
    """Shard entries as Ray tasks or worker processes finish them (a dead worker's shards run
    again in a fresh pool: shards are written atomically and are pure functions of their spec,
    so a rerun neither loses nor duplicates anything)."""
    run = _pool.ray_jobs if backend == "ray" else _pool.run_jobs
    for _, entry in run(_worker, jobs, workers):
        yield entry


def _learner_totals(config: CollectConfig, entries: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """A learner data set's manifest figures: queries the model planned, and its failures."""
    if not config.learner.model:
        return {}
    entries = list(entries)
    queries = sum(e["attempted"] for e in entries)
    failures = sum(e["learner_failures"] for e in entries)
    return {"learner_queries": queries, "learner_failures": failures,
            "learner_success": 1.0 - failures / queries if queries else None}


def _drop_temporary_files(out: Path) -> None:
    """Temporary files of shards cut off mid-write (atomic writes rename only finished files):
    never data, safe to drop while no collector writes here (one per directory at a time)."""
    for stale in [*out.glob(".*.tmp"), *(out / "shards").glob(".*.tmp")]:
        stale.unlink(missing_ok=True)


def collect(config: CollectConfig, out: str | Path, *, workers: int | None = None,
            backend: str = "process", progress: bool = True, overwrite: bool = False) -> dict[str, Any]:
    """Collect (or finish collecting) the data set into ``out``; returns the manifest.

    ``backend``: "process" (a local process pool, ``workers`` processes, default all cores),
    "serial" (in this process) or "ray" (Ray tasks; ``RAY_ADDRESS`` joins a cluster).

    Interrupted (KeyboardInterrupt, e.g. Ctrl-C): no shard is started after it, the shards in
    flight are dropped (their workers are ended; an unfinished shard never reaches its file
    name), the manifest is written listing every finished shard, and the exception goes on to
    the caller. Rerunning the same call continues to the bytes of an uninterrupted run.
    """
    out = Path(out)
    if backend not in ("process", "serial", "ray"):
        raise ValueError(f"backend: expected 'process', 'serial' or 'ray', got {backend!r}")
    workers = workers or os.cpu_count() or 1
    if workers < 1:
        raise ValueError(f"workers: expected >= 1, got {workers}")
    manifest_path = out / shard_io.MANIFEST
    if manifest_path.is_file() and not overwrite:
        old = shard_io.load_manifest(out)
        if old.get("config_digest") != config.digest():
            raise ValueError(f"out: '{out}' holds a data set collected with other settings; "
                             "choose another directory or pass overwrite=True (--overwrite)")
    _drop_temporary_files(out)
    specs = plan_shards(config)
    entries: dict[str, dict[str, Any]] = {}
    todo = []
    for spec in specs:
        entry = _existing_entry(config, spec, out)
        if entry is not None:
            entries[spec.file] = entry
        else:
            todo.append(spec)

    def write_manifest(complete: bool, seconds: float) -> dict[str, Any]:
        manifest = {"format": FORMAT, "version": shard_io.SHARD_VERSION, "config": config.to_dict(),
                    "config_digest": config.digest(), "robot": robot, "complete": complete,
                    "paths": sum(e["paths"] for e in entries.values()),
                    **_learner_totals(config, entries.values()),
                    "shards": [entries[s.file] for s in specs if s.file in entries],
                    "last_run_seconds": round(seconds, 3)}
        shard_io.write_manifest(out, manifest)
        return manifest

    robot = robot_spec.robot_record(config.load_robot(), config.robot, config.srdf or None)
    total = sum(s.n_paths for s in specs)
    start = time.perf_counter()
    from tqdm import tqdm

    bar = tqdm(total=total, initial=total - sum(s.n_paths for s in todo),
               unit="query" if config.learner.model else "path",
               desc="collect", disable=not progress, smoothing=0.05)
    out.mkdir(parents=True, exist_ok=True)
    write_manifest(not todo, 0.0)
    results = None
    try:
        if backend == "serial" or (backend == "process" and workers == 1):
            for spec in todo:
                entries[spec.file] = run_shard(config, spec, out, progress=bar.update)
                write_manifest(False, time.perf_counter() - start)
        else:
            jobs = [(config.to_dict(), spec, str(out)) for spec in todo]
            results = _results(jobs, workers, backend)
            for entry in results:
                entries[entry["file"]] = entry
                bar.update(entry["attempted"] if config.learner.model else entry["paths"])
                write_manifest(False, time.perf_counter() - start)
    except BaseException:
        if results is not None:
            results.close()  # ends the pool: its workers are killed and joined
        _drop_temporary_files(out)  # the workers are gone: what they were writing is no data
        # A shard can reach its file name after its result was last collected (a worker finishing
        # as the interrupt came, or the serial loop cut off between the write and its entry):
        # it is finished data, so the manifest lists it too.
        for spec in todo:
            if spec.file not in entries and (entry := _existing_entry(config, spec, out)) is not None:
                entries[spec.file] = entry
        write_manifest(False, time.perf_counter() - start)  # every shard finished so far
        raise
    finally:
        bar.close()
    # A worker killed mid-write (the pool reran its shard) leaves its temporary file behind; every
    # worker is gone now, so what remains is no data.
    _drop_temporary_files(out)
    return write_manifest(True, time.perf_counter() - start)
