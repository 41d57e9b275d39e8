"""Running the evaluation: every planner variant on every query of a suite, in parallel,
seeded, resumable (SPEC.md section 6).

Work is split into jobs of a few queries of one (environment, variant). A process pool runs
them (``spawn`` workers, each building a checker once per environment and loading each model
once, torch limited to one thread); the main process appends one JSON line per run to
``runs.jsonl`` (flushed and fsynced per job), so an interrupted evaluation continues where it
stopped: runs already in the file with the same settings are not planned again.

Budget rule (the paper's): in each environment the classical variants "rrt-connect" and
"informed-rrt-star" get SIMPNet's mean planning time there as their time limit, so SIMPNet
runs first; their "-1s" twins get a fixed budget (default 1 s). Seeds are hashes of (base
seed, suite, environment, query, variant), so results do not depend on scheduling.
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import math
import multiprocessing
import os
import platform
import socket
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from simpnet import _core
from simpnet.eval.suites import Environment, load_suite
from simpnet.neural import replan_resolutions_for
from simpnet.workspaces import network_boxes

__all__ = [
    "DEFAULT_VARIANTS",
    "QUICK_VARIANTS",
    "VARIANTS",
    "EvalConfig",
    "Variant",
    "find_model",
    "load_runs",
    "run_eval",
]


RUNS_FILE = "runs.jsonl"
CONFIG_FILE = "config.json"
RUN_FORMAT = "simpnet.eval.run"


@dataclass(frozen=True)
class Variant:
    """One planner setting of the evaluation.

    ``budget``: "neural" (``EvalConfig.neural_time_limit``), "simpnet-mean" (the paper's rule:
    SIMPNet's mean planning time in the environment) or "fixed" (``EvalConfig.fixed_budget``).
    ``options`` are extra keyword options of ``simpnet.plan``.
    """

    id: str
    label: str
    planner: str
    budget: str
    options: tuple[tuple[str, Any], ...] = ()

    @property
    def neural(self) -> bool:
        return self.budget == "neural"


VARIANTS: dict[str, Variant] = {v.id: v for v in (
    Variant("simpnet", "SIMPNet", "simpnet", "neural"),
    Variant("simpnet-relaxedfk", "RelaxedFK-SIMPNet", "simpnet-relaxedfk", "neural"),
    Variant("mpnet", "MPNet", "mpnet", "neural"),
    Variant("kg-planner", "KG-Planner", "kg-planner", "neural"),
    Variant("simpnet-hybrid", "SIMPNet hybrid", "simpnet", "neural", (("fallback", True),)),
    Variant("rrt-connect", "Bi-RRT", "rrt-connect", "simpnet-mean"),
    Variant("informed-rrt-star", "IRRT*", "informed-rrt-star", "simpnet-mean"),
    Variant("rrt-connect-1s", "Bi-RRT (fixed)", "rrt-connect", "fixed"),
    Variant("informed-rrt-star-1s", "IRRT* (fixed)", "informed-rrt-star", "fixed"),
)}
"""Every variant id ``run_eval(planners=...)`` accepts, in table order."""

DEFAULT_VARIANTS = tuple(VARIANTS)
#: ``quick=True`` runs these unless ``planners`` says otherwise.
QUICK_VARIANTS = ("simpnet", "rrt-connect", "informed-rrt-star")
#: Queries per environment in quick mode.
QUICK_QUERIES = 5


@dataclass(frozen=True)
class EvalConfig:
    """Settings of one evaluation; runs made with other settings are not reused on resume.

    ``plan_resolution``: motion-check step (rad) every planner plans with (classical
    ``resolution``, neural ``resolution``; the neural replanning resolutions are SPEC's
    (0.04, 0.04, 0.03, 0.02, 0.02) scaled by plan_resolution / 0.05). ``validate_resolution``:
    the step at which every returned path is re-checked by the evaluator before it counts as a
    success. ``neural_time_limit``: wall-clock cap (s) of a neural plan. ``fixed_budget``: the
    "-1s" classical variants' time limit (s). ``min_budget``: floor (s) of the budget rule's
    time limit. ``seed``: base of every plan's seed.
    """

    plan_resolution: float = 0.01
    validate_resolution: float = 0.002
    neural_time_limit: float = 5.0
    fixed_budget: float = 1.0
    min_budget: float = 0.001
    seed: int = 0
    chunk_size: int = 5

    def __post_init__(self) -> None:
        for name in ("plan_resolution", "validate_resolution", "neural_time_limit", "fixed_budget",
                     "min_budget"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value <= 0:
                raise ValueError(f"{name}: expected a finite number > 0, got {value!r}")
            object.__setattr__(self, name, float(value))
        for name, low in (("seed", 0), ("chunk_size", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name}: expected an int >= {low}, got {value!r}")

    def replan_resolutions(self) -> list[float]:
        return replan_resolutions_for(self.plan_resolution)

    def fingerprint(self) -> dict[str, Any]:
        """The settings a stored run must share to be reused (chunk_size is scheduling only)."""
        d = asdict(self)
        d.pop("chunk_size")
        return d


# -- models --------------------------------------------------------------------------------------

def _model_dirs(models_dir: str | os.PathLike | None) -> list[Path]:
    if models_dir is not None:
        return [Path(models_dir)]
    dirs = [Path("models")]
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "pyproject.toml").is_file() and (parent / "models").is_dir():
            dirs.append(parent / "models")
            break
    dirs.append(here.parent.parent / "models")  # simpnet/models: the package's shipped models
    return dirs


def find_model(planner: str, family: str, models_dir: str | os.PathLike | None = None) -> Path | None:
    """The sampler file of neural ``planner`` for models trained on ``family``, or None.

    Looks for ``<dir>/<planner>-<family>.pt`` (what ``simpnet export`` is told to write, e.g.
    ``models/simpnet-complex.pt``), then ``<dir>/<planner>.pt``, in ``models_dir`` when given,
    else in ``./models``, the source checkout's ``models/`` and the package's shipped
    ``simpnet/models/``.
    """
    for d in _model_dirs(models_dir):
        for name in (f"{planner}-{family}.pt", f"{planner}.pt"):
            if (d / name).is_file():
                return (d / name).resolve()
    return None


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# -- jobs and workers ----------------------------------------------------------------------------

def plan_seed(base: int, suite: str, env: str, query: int, variant: str) -> int:
    """The seed of one plan: a hash of its identity, so it does not depend on scheduling."""
    text = f"{base}/{suite}/{env}/{query}/{variant}"
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "little")


@dataclass
class _Job:
    suite: str
    env: str
    variant: str
    planner: str
    time_limit: float
    options: dict[str, Any]
    model: str | None
    model_sha: str | None
    queries: list[tuple[int, list[float], list[float], bool]]
    seed: int
    validate_resolution: float
    budget: str


_STATE: dict[str, Any] = {}


def _init_worker(scenes: dict[str, dict[str, Any]]) -> None:
    """A pool worker: one thread for torch (set before torch is imported), then the state."""
    os.environ["OMP_NUM_THREADS"] = "1"
    os.environ["MKL_NUM_THREADS"] = "1"
    _init_state(scenes)


def _init_state(scenes: dict[str, dict[str, Any]]) -> None:
    """Per-process state: the suite's scenes; checkers and samplers are built on first use."""
    _STATE.clear()
    _STATE.update(scenes=scenes, checkers={}, samplers={})


def _checker(env: str) -> _core.CollisionChecker:
    checkers = _STATE["checkers"]
    if env not in checkers:
        from simpnet.scene import Scene  # noqa: PLC0415
        checkers[env] = _core.CollisionChecker(_core.Robot.ur5e(), Scene.from_dict(_STATE["scenes"][env]))
    return checkers[env]


def _sampler(path: str) -> Any:
    samplers = _STATE["samplers"]
    if path not in samplers:
        from simpnet import neural  # noqa: PLC0415 - imports torch lazily
        samplers[path] = neural.TorchSampler(path, num_threads=1)
    return samplers[path]


def _run_job(job: _Job) -> list[dict[str, Any]]:
    import simpnet  # noqa: PLC0415

    checker = _checker(job.env)
    model = _sampler(job.model) if job.model else None
    records = []
    for index, start, goal, hard in job.queries:
        seed = plan_seed(job.seed, job.suite, job.env, index, job.variant)
        record: dict[str, Any] = {
            "format": RUN_FORMAT, "suite": job.suite, "environment": job.env, "query": index,
            "hard": hard, "variant": job.variant, "planner": job.planner, "budget": job.budget,
            "time_limit": job.time_limit, "seed": seed, "model": job.model, "model_sha": job.model_sha,
        }
        wall = time.perf_counter()
        cpu = time.process_time()  # this process's CPU time: wall >> cpu means CPU contention
        try:
            result = simpnet.plan(np.asarray(start), np.asarray(goal), checker, planner=job.planner,
                                  model=model, time_limit=job.time_limit, seed=seed, **job.options)
        except Exception as err:  # recorded, not raised: one bad run must not end the evaluation
            record.update(status="error", error=f"{type(err).__name__}: {err}", planner_success=False,
                          cpu_time=time.process_time() - cpu,
                          valid=None, solved=False, planning_time=time.perf_counter() - wall,
                          cost=None, length=None, waypoints=0, collision_checks=None,
                          motion_checks=None, stats={}, path=None)
            records.append(record)
            continue
        cpu_time = time.process_time() - cpu
        path = np.asarray(result.path, dtype=np.float64)
        valid = None
        if result.success:
            valid = bool(len(path) >= 2 and np.allclose(path[0], start, atol=1e-6)
                         and np.allclose(path[-1], goal, atol=1e-6)
                         and checker.check_path(path, job.validate_resolution))
        stats = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                 for k, v in dict(result.stats).items()}
        record.update(
            status=result.status, error=None, planner_success=bool(result.success), valid=valid,
            solved=bool(result.success and valid), planning_time=float(result.planning_time),
            cpu_time=cpu_time,
            cost=float(result.cost) if result.success else None,
            length=float(simpnet.path_length(path)) if result.success else None,
            waypoints=int(len(path)), collision_checks=stats.get("collision_checks"),
            motion_checks=stats.get("motion_checks"), stats=stats,
            path=path.tolist() if result.success else None)
        records.append(record)
    return records


# -- the run -------------------------------------------------------------------------------------

def _write_records(f: Any, records: Iterable[dict[str, Any]]) -> None:
    for r in records:
        f.write(json.dumps(r, allow_nan=False) + "\n")
    f.flush()
    os.fsync(f.fileno())


def load_runs(run_dir: str | os.PathLike) -> list[dict[str, Any]]:
    """The records in ``run_dir/runs.jsonl`` (a torn last line, from a killed run, is skipped)."""
    path = Path(run_dir) / RUNS_FILE
    if not path.is_file():
        return []
    records = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return records


def _drop_torn_tail(path: Path) -> None:
    """Cut a last line without its newline (a run killed mid-write), so appends start clean."""
    if not path.is_file():
        return
    with open(path, "rb+") as f:
        size = f.seek(0, os.SEEK_END)
        if size == 0:
            return
        f.seek(size - 1)
        if f.read(1) == b"\n":
            return
        keep = 0
        step = 1 << 16
        pos = size
        while pos > 0:  # find the last newline, reading backwards
            start = max(0, pos - step)
            f.seek(start)
            chunk = f.read(pos - start)
            i = chunk.rfind(b"\n")
            if i >= 0:
                keep = start + i + 1
                break
            pos = start
        f.truncate(keep)


def _signature(r: dict[str, Any]) -> tuple[Any, ...]:
    return (r["variant"], r["planner"], r["model_sha"], round(float(r["time_limit"]), 12))


def _variants(planners: Sequence[str] | None, quick: bool) -> list[str]:
    chosen = list(QUICK_VARIANTS if quick else DEFAULT_VARIANTS) if planners is None else list(planners)
    unknown = [p for p in chosen if p not in VARIANTS]
    if unknown or not chosen:
        raise ValueError(f"planners: expected some of {', '.join(VARIANTS)}, got {chosen!r}")
    return [v for v in VARIANTS if v in chosen]  # table order, no duplicates


def _env_variants(env: Environment, variants: list[str]) -> list[str]:
    return [v for v in variants if env.planners is None or v in env.planners]


def run_eval(suite: str | os.PathLike = "paper", *, quick: bool = False,
             planners: Sequence[str] | None = None, out_dir: str | os.PathLike = "results",
             workers: int | None = None, models_dir: str | os.PathLike | None = None,
             resume: bool = True, progress: bool = True, config: EvalConfig | None = None,
             quick_queries: int = QUICK_QUERIES, suites_dir: str | os.PathLike | None = None,
             report: bool = True) -> Path:
    """Run the evaluation protocol (SPEC.md section 6) on a suite and write its results.

    Args:
        suite: a suite name ("paper", "obstacles", "extended"; see ``simpnet.eval.suites``) or
            a suite .json file.
        quick: the first ``quick_queries`` (default 5) queries of every environment, and by
            default only the variants in :data:`QUICK_VARIANTS`; results go to a folder of
            their own (``<suite>-quick``).
        planners: variant ids (:data:`VARIANTS`: the six planners of the paper, "simpnet-hybrid"
            and the fixed-budget classical twins "rrt-connect-1s", "informed-rrt-star-1s");
            default all of them. A neural variant whose model file is missing
            (:func:`find_model`) is skipped in that environment, with a note in the outputs.
        out_dir: results root; this run writes ``out_dir/<suite>[-quick]/``.
        workers: worker processes (default: the machine's cores); 0 or 1 plans in this process.
        models_dir: folder of trained models ``<planner>-<family>.pt`` (default: see
            :func:`find_model`).
        resume: reuse the runs already in ``runs.jsonl`` that were made with the same settings
            (False: start the file afresh).
        progress: a tqdm progress bar on stderr.
        config: resolutions, budgets and seed (:class:`EvalConfig`; default its defaults).
        suites_dir: where suite names are looked up first (see ``load_suite``).
        report: write the tables, figures and OMPL logs when done (``simpnet.eval.report``).

    Returns:
        The run folder: ``runs.jsonl`` (every run), ``config.json`` and, with ``report``,
        ``results.json``, ``tables.md``, ``table*.csv``, ``<suite>.ompl.log``, ``figures/``.

    Raises:
        ValueError: an unknown suite or variant, bad settings, or (with ``resume``) a run folder
            holding results of other settings or another suite.
    """
    config = EvalConfig() if config is None else config
    if not isinstance(config, EvalConfig):
        raise ValueError(f"config: expected an EvalConfig, got {type(config).__name__}")
    the_suite = load_suite(suite, suites_dir)
    if quick:
        the_suite = the_suite.subset(quick_queries)
    variants = _variants(planners, quick)
    if workers is None:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ValueError(f"workers: expected an int >= 0, got {workers!r}")
    robot_names = {env.query_set.robot for env in the_suite.environments}
    if robot_names != {"ur5e"}:
        raise ValueError(f"suite: the evaluation plans for the UR5e only, got robots {sorted(robot_names)}")

    run_dir = Path(out_dir) / (the_suite.name + ("-quick" if quick else ""))
    run_dir.mkdir(parents=True, exist_ok=True)
    fingerprint = {"suite": the_suite.name, "suite_sha256": the_suite.digest(), **config.fingerprint()}
    config_path = run_dir / CONFIG_FILE
    runs_path = run_dir / RUNS_FILE
    if resume and config_path.is_file():
        old = json.loads(config_path.read_text(encoding="utf-8")).get("fingerprint")
        if old != fingerprint and runs_path.is_file():
            raise ValueError(f"out_dir: {str(run_dir)!r} holds runs made with other settings or "
                             f"problems ({old} vs {fingerprint}); pass resume=False to start afresh "
                             "or choose another out_dir")
    old_header: dict[str, Any] = {}
    if resume and config_path.is_file() and runs_path.is_file():
        old_header = json.loads(config_path.read_text(encoding="utf-8"))
    invocations: list[dict[str, Any]] = old_header.get("invocations", [])
    if not resume:
        runs_path.unlink(missing_ok=True)

    # Models and notes.
    notes: list[str] = []
    models: dict[tuple[str, str], tuple[str, str] | None] = {}
    for env in the_suite.environments:
        for vid in _env_variants(env, variants):
            v = VARIANTS[vid]
            if not v.neural or (v.planner, env.model_family) in models:
                continue
            path = find_model(v.planner, env.model_family, models_dir)
            models[(v.planner, env.model_family)] = None if path is None else (str(path), _sha256(path))
            if path is None:
                notes.append(f"{v.planner}: no model for the {env.model_family} family "
                             f"({v.planner}-{env.model_family}.pt not found"
                             f"{' in ' + str(models_dir) if models_dir else ''}); its variants were "
                             f"skipped in the {env.model_family} environments")

    done: dict[tuple[str, int, str], dict[str, Any]] = {}
    for r in (load_runs(run_dir) if resume else []):
        done[(r["environment"], r["query"], r["variant"])] = r

    started = time.time()
    header = {"format": "simpnet.eval.config", "fingerprint": fingerprint, "config": asdict(config),
              "variants": variants, "workers": workers, "quick": quick,
              "models": {f"{p}-{fam}": m for (p, fam), m in models.items()}, "notes": notes,
              "host": socket.gethostname(), "platform": platform.platform(),
              "cpu": _cpu_name(), "cpu_count": os.cpu_count(), "started": time.strftime(
                  "%Y-%m-%d %H:%M:%S", time.localtime(started)),
              "environments": [_env_meta(env) for env in the_suite.environments],
              "budget_fallback": []}

    def spec(env: Environment, vid: str, time_limit: float) -> tuple[list[_Job], int]:
        """Jobs for the queries of (env, vid) not yet done with this signature."""
        v = VARIANTS[vid]
        model = models.get((v.planner, env.model_family)) if v.neural else None
        if v.neural and model is None:
            return [], 0
        options: dict[str, Any] = {"resolution": config.plan_resolution, **dict(v.options)}
        if v.neural:
            options["replan_resolutions"] = config.replan_resolutions()
            options["obstacles"] = network_boxes(env.query_set.scene).tolist()  # the paper's view
        want = (vid, v.planner, model[1] if model else None, round(float(time_limit), 12))
        qs = env.query_set
        todo = [(i, qs.queries[i, 0].tolist(), qs.queries[i, 1].tolist(), bool(qs.hard[i]))
                for i in range(len(qs))
                if not ((env.name, i, vid) in done and _signature(done[(env.name, i, vid)]) == want)]
        jobs = [_Job(suite=the_suite.name, env=env.name, variant=vid, planner=v.planner,
                     time_limit=float(time_limit), options=options,
                     model=model[0] if model else None, model_sha=model[1] if model else None,
                     queries=todo[k:k + config.chunk_size], seed=config.seed,
                     validate_resolution=config.validate_resolution, budget=v.budget)
                for k in range(0, len(todo), config.chunk_size)]
        return jobs, len(todo)

    def simpnet_mean(env: Environment) -> float | None:
        """SIMPNet's mean planning time in ``env`` from runs of the current model, when complete."""
        model = models.get(("simpnet", env.model_family))
        if model is None:
            model = (None, _model_sha_of_done(env))
        want = ("simpnet", "simpnet", model[1], round(config.neural_time_limit, 12))
        times = [done[(env.name, i, "simpnet")]["planning_time"] for i in range(len(env))
                 if (env.name, i, "simpnet") in done and _signature(done[(env.name, i, "simpnet")]) == want]
        if not times or len(times) < len(env):
            return None
        return max(config.min_budget, float(np.mean(times)))

    def _model_sha_of_done(env: Environment) -> str | None:
        """SIMPNet not asked for in this call: the model of its stored runs here, if any."""
        path = find_model("simpnet", env.model_family, models_dir)
        return _sha256(path) if path is not None else None

    # Phase order: SIMPNet, the other neural and fixed-budget variants, then the budget-rule
    # variants of each environment once SIMPNet's mean time there is known.
    ready: list[_Job] = []
    deferred: dict[str, list[str]] = {}
    total = 0
    for env in the_suite.environments:
        for vid in _env_variants(env, variants):
            v = VARIANTS[vid]
            if v.budget == "simpnet-mean":
                deferred.setdefault(env.name, []).append(vid)
                continue
            limit = config.neural_time_limit if v.neural else config.fixed_budget
            jobs, n = spec(env, vid, limit)
            ready.extend(jobs)
            total += n
    ready.sort(key=lambda j: j.variant != "simpnet")
    runs_simpnet = "simpnet" in variants
    for env_name, vids in list(deferred.items()):
        env = the_suite.environment(env_name)
        if simpnet_mean(env) is not None:  # SIMPNet's runs here are already in the folder
            continue
        if not runs_simpnet or models.get(("simpnet", env.model_family)) is None:
            header["budget_fallback"].append(env_name)
            notes.append(f"{env_name}: SIMPNet did not run, so the budget rule had no time; "
                         f"{', '.join(vids)} got the fixed budget ({config.fixed_budget:g} s)")
            for vid in vids:
                jobs, n = spec(env, vid, config.fixed_budget)
                ready.extend(jobs)
                total += n
            del deferred[env_name]
    # Budget-rule runs still to do are counted once SIMPNet's time is known; estimate for the bar.
    for env_name, vids in deferred.items():
        env = the_suite.environment(env_name)
        total += len(vids) * len(env)  # an upper bound, corrected when submitted
    # The folder's report covers every variant it holds: merge what earlier calls recorded.
    old_variants = [v for v in old_header.get("variants", []) if v in VARIANTS]
    header["variants"] = [v for v in VARIANTS if v in variants or v in old_variants]
    header["models"] = {**old_header.get("models", {}), **header["models"]}
    if not any(VARIANTS[v].budget == "simpnet-mean" for v in variants):
        header["budget_fallback"] = old_header.get("budget_fallback", [])
    def still_true(note: str) -> bool:
        for key, model in header["models"].items():
            planner, family = key.rsplit("-", 1)
            if note.startswith(f"{planner}: no model for the {family} family") and model is not None:
                return False
        env = note.split(":", 1)[0]
        return not ("budget rule" in note and env not in header["budget_fallback"])

    notes += [n for n in old_header.get("notes", []) if n not in notes and still_true(n)]
    header["notes"] = notes
    from simpnet._atomic import atomic_write_text  # noqa: PLC0415
    atomic_write_text(config_path, json.dumps(header, indent=1) + "\n")

    bar = None
    if progress:
        from tqdm import tqdm  # noqa: PLC0415
        bar = tqdm(total=total, unit="plan", desc=f"eval {run_dir.name}", dynamic_ncols=True)

    scenes = {env.name: env.query_set.scene.to_dict() for env in the_suite.environments}
    _drop_torn_tail(runs_path)
    with open(runs_path, "a", encoding="utf-8") as out:
        def finished(records: list[dict[str, Any]]) -> None:
            _write_records(out, records)
            for r in records:
                done[(r["environment"], r["query"], r["variant"])] = r
            if bar is not None:
                bar.update(len(records))

        def release() -> list[_Job]:
            """Budget-rule jobs of environments whose SIMPNet runs are all done."""
            out_jobs = []
            for env_name in list(deferred):
                env = the_suite.environment(env_name)
                limit = simpnet_mean(env)
                if limit is None:
                    continue
                for vid in deferred.pop(env_name):
                    jobs, n = spec(env, vid, limit)
                    out_jobs.extend(jobs)
                    if bar is not None:
                        bar.total -= len(env) - n
                        bar.refresh()
            return out_jobs

        ready.extend(release())
        if workers <= 1:
            _run_serial(ready, scenes, finished, release)
        else:
            _run_pool(ready, scenes, workers, finished, release)
        if deferred:  # SIMPNet runs ended in errors for an environment (cannot happen normally)
            raise RuntimeError(f"eval: budget-rule runs never started for {sorted(deferred)}")
    if bar is not None:
        bar.close()

    header["finished"] = time.strftime("%Y-%m-%d %H:%M:%S")
    header["last_run_seconds"] = time.time() - started
    header["invocations"] = invocations + [{"started": header["started"], "seconds": time.time() - started,
                                            "workers": workers, "variants": variants}]
    atomic_write_text(config_path, json.dumps(header, indent=1) + "\n")
    if report:
        from simpnet.eval.report import write_report  # noqa: PLC0415
        write_report(run_dir, the_suite)
    return run_dir


def _run_serial(ready: list[_Job], scenes: dict[str, Any], finished: Any, release: Any) -> None:
    saved = dict(_STATE)
    threads = None
    try:
        if any(job.model for job in ready):  # TorchSampler(num_threads=1) is process-wide
            import torch  # noqa: PLC0415
            threads = torch.get_num_threads()
        _init_state(scenes)
        queue = list(ready)
        while queue:
            finished(_run_job(queue.pop(0)))
            queue.extend(release())
    finally:
        _STATE.clear()
        _STATE.update(saved)
        if threads is not None:
            import torch  # noqa: PLC0415
            torch.set_num_threads(threads)


#: Fresh pools _run_pool starts after a worker died (killed, out of memory) mid-job.
POOL_RESTARTS = 3


def _run_pool(ready: list[_Job], scenes: dict[str, Any], workers: int, finished: Any, release: Any) -> None:
    """Runs the jobs in worker processes. A worker that dies breaks the pool: the jobs whose
    records were not written yet run again in a fresh pool (records are written only when a whole
    job returns, and seeds do not depend on scheduling, so nothing is lost or written twice)."""
    from concurrent.futures.process import BrokenProcessPool  # noqa: PLC0415

    context = multiprocessing.get_context("spawn")  # fork() of a threaded process is unsafe
    todo = list(ready)
    for attempt in range(POOL_RESTARTS + 1):
        with cf.ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_init_worker,
                                    initargs=(scenes,)) as pool:
            jobs = {pool.submit(_run_job, job): job for job in todo}
            pending = set(jobs)
            try:
                while pending:
                    done_now, pending = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
                    # Results first: a broken pool fails every unfinished future at once.
                    for future in sorted(done_now, key=lambda f: f.exception() is not None):
                        records = future.result()
                        todo.remove(jobs.pop(future))
                        finished(records)
                    for job in release():
                        todo.append(job)
                        future = pool.submit(_run_job, job)
                        jobs[future] = job
                        pending.add(future)
                return
            except BrokenProcessPool:
                if attempt == POOL_RESTARTS:
                    raise
                import logging  # noqa: PLC0415

                logging.getLogger("simpnet.eval").warning(
                    "eval: a worker died; running %d unfinished job(s) in a fresh pool", len(todo))
            except BaseException:
                for future in pending:
                    future.cancel()
                raise


def _env_meta(env: Environment) -> dict[str, Any]:
    return {"name": env.name, "family": env.family, "seen": env.seen, "n_objects": env.n_objects,
            "model_family": env.model_family, "tables": list(env.tables),
            "planners": None if env.planners is None else list(env.planners),
            "n_queries": len(env), "n_hard": int(np.sum(env.query_set.hard)),
            "workspace_seed": env.query_set.seed, "query_seed": env.query_set.query_seed}


def _cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def current_runs(run_dir: str | os.PathLike) -> list[dict[str, Any]]:
    """The latest record of every (environment, query, variant) in ``run_dir/runs.jsonl``."""
    latest: dict[tuple[str, int, str], dict[str, Any]] = {}
    for r in load_runs(run_dir):
        latest[(r["environment"], r["query"], r["variant"])] = r
    return list(latest.values())

