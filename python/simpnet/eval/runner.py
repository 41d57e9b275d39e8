"""Running the evaluation: every planner variant on every query of a suite, in parallel,
seeded, resumable (SPEC.md section 6).

Work is split into jobs of a few queries of one (environment, variant) (``simpnet.eval.jobs``).
Worker processes run them (``simpnet._pool``, or Ray tasks); the main process appends one JSON
line per run to ``runs.jsonl`` (``simpnet.eval.records``), so an interrupted evaluation
continues where it stopped: runs already in the file with the same settings are not planned
again.

Budget rule (the paper's): in each environment the classical variants "rrt-connect" and
"informed-rrt-star" get SIMPNet's mean planning time there as their time limit, so SIMPNet
runs first; their "-1s" twins get a fixed budget (default 1 s). Seeds are hashes of (base
seed, suite, environment, query, variant), so results do not depend on scheduling.
"""

from __future__ import annotations

import json
import logging
import os
import platform
import socket
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any, Iterable, Iterator, Sequence

import numpy as np

from simpnet import _pool
from simpnet._atomic import atomic_write_text
from simpnet._paths import file_name, inside
from simpnet._provenance import cpu_name, git_commit, sha256_file
from simpnet.eval import jobs as job_runner
from simpnet.eval.jobs import Job
from simpnet.eval.records import (CONFIG_FILE, RUNS_FILE, drop_torn_tail, load_runs, options_digest, run_key,
                                  signature, write_records)
from simpnet.eval.report import write_report
from simpnet.eval.suites import Environment, Suite, load_suite
from simpnet.eval.variants import (BUDGET_PLANNER, QUICK_QUERIES, VARIANTS, EvalConfig, runs_here,
                                   select_variants)
from simpnet.neural import declared_metadata
from simpnet.neural import native_path
from simpnet.planners import find_model
from simpnet.robot_spec import check_robot, load_robot, resolve_spec
from simpnet.workspaces import network_boxes

__all__ = ["BACKENDS", "run_eval"]

#: Where jobs run: "process" (a local pool; 0 or 1 workers plan in this process) or "ray".
BACKENDS = ("process", "ray")

_log = logging.getLogger("simpnet.eval")


def run_eval(suite: str | os.PathLike | Suite = "paper", *, quick: bool = False,
             planners: Sequence[str] | None = None, out_dir: str | os.PathLike = "results",
             workers: int | None = None, models_dir: str | os.PathLike | None = None,
             resume: bool = True, progress: bool = True, config: EvalConfig | None = None,
             quick_queries: int = QUICK_QUERIES, suites_dir: str | os.PathLike | None = None,
             report: bool = True, backend: str = "process", robot: str | os.PathLike | None = None,
             srdf: str | os.PathLike | None = None, anytime: bool = False) -> Path:
    """Run the evaluation protocol (SPEC.md section 6) on a suite and write its results.

    Args:
        suite: a suite name ("paper", "obstacles", "extended"; see ``simpnet.eval.suites``),
            a suite .json file, or a :class:`Suite`.
        quick: the first ``quick_queries`` (default 5) queries of every environment, and by
            default only the variants in ``QUICK_VARIANTS``; results go to a folder of
            their own (``<suite>-quick``).
        planners: variant ids (``simpnet.eval.variants.VARIANTS``: the neural planners,
            "simpnet-hybrid", the classical baselines and their fixed-budget "-1s" twins);
            default all of them. A neural variant whose model file is missing
            (``simpnet.planners.find_model``) is skipped in that environment, with a note.
        out_dir: results root; this run writes ``out_dir/<suite>[-quick]/``.
        workers: worker processes (default: the machine's cores); 0 or 1 plans in this process.
        models_dir: folder of trained models ``<planner>-<family>.pt`` (default: see
            ``simpnet.planners.find_model``).
        resume: reuse the runs already in ``runs.jsonl`` that were made with the same settings
            (the same variant, planner, model file, time limit and planner options; a run of
            other options, e.g. a variant's definition in another release, runs again)
            (False: start the file afresh).
        progress: a tqdm progress bar on stderr.
        config: resolutions, budgets and seed (:class:`EvalConfig`; default its defaults).
        suites_dir: where suite names are looked up first (see ``load_suite``).
        report: write the tables, figures and OMPL logs when done (``simpnet.eval.report``).
        backend: "process" (local worker processes) or "ray" (Ray tasks, ``workers`` CPUs of a
            local Ray instance, or the cluster ``RAY_ADDRESS`` names).
        robot, srdf: the robot (simpnet.robot_spec: a URDF path or a shipped name; default the
            UR5e) and its SRDF. For another robot a suite name is built for it (its queries
            sampled for that robot, see ``load_suite``) and named ``<suite>-<robot>``; every
            model found must have been trained for it (ValueError naming both otherwise).
        anytime: also run SIMPNet in anytime mode (variant "simpnet-anytime", SPEC 5.7) and the
            anytime hybrid with the library's defaults ("simpnet-anytime-hybrid").

    Returns:
        The run folder: ``runs.jsonl`` (every run), ``config.json`` and, with ``report``,
        ``results.json``, ``tables.md``, ``table*.csv``, ``<suite>.ompl.log``, ``figures/``.

    Raises:
        ValueError: an unknown suite, variant or backend, bad settings, a suite or environment
            name that is no plain file name, or (with ``resume``) a run folder holding results
            of other settings or another suite.
    """
    config = EvalConfig() if config is None else config
    if not isinstance(config, EvalConfig):
        raise ValueError(f"config: expected an EvalConfig, got {type(config).__name__}")
    if backend not in BACKENDS:
        raise ValueError(f"backend: expected one of {BACKENDS}, got {backend!r}")
    arm = load_robot(robot, srdf, argument="robot")
    robot_key = (resolve_spec(robot), str(Path(srdf).resolve()) if srdf else "")
    the_suite = suite if isinstance(suite, Suite) else load_suite(suite, suites_dir, robot=arm)
    if quick:
        the_suite = the_suite.subset(quick_queries)
    variants = select_variants(planners, quick, anytime)
    if workers is None:
        workers = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ValueError(f"workers: expected an int >= 0, got {workers!r}")
    robot_names = {env.query_set.robot for env in the_suite.environments}
    if robot_names != {arm.name}:
        raise ValueError(f"suite: its queries are for robots {sorted(robot_names)}, the evaluation's "
                         f"robot is {arm.name!r} (pass robot=, --robot)")
    evaluation = _Evaluation(the_suite, variants, config, Path(out_dir), quick=quick,
                             models_dir=models_dir, resume=resume, workers=workers, robot=robot_key)
    for (planner, family), found in evaluation.models.items():
        if found is not None:
            meta = declared_metadata(found[0])
            check_robot({"name": meta.get("robot"), "dof": meta.get("dof"),
                         "urdf_sha256": meta.get("robot_sha256")}, arm, f"model {found[0]}",
                        other="the evaluation's robot")
    evaluation.execute(progress, backend)
    if report:
        write_report(evaluation.run_dir)
    return evaluation.run_dir


def _env_variants(env: Environment, variants: list[str]) -> list[str]:
    return [v for v in variants if runs_here(v, env.planners)]


class _Evaluation:
    """One ``run_eval`` call: the run folder and its header, the models, the runs already done,
    and the scheduling (SIMPNet first; each environment's budget-rule jobs once SIMPNet's mean
    time there is known)."""

    def __init__(self, suite: Suite, variants: list[str], config: EvalConfig, out_dir: Path, *,
                 quick: bool, models_dir: str | os.PathLike | None, resume: bool, workers: int,
                 robot: tuple[str, str] = ("ur5e", "")) -> None:
        self.suite, self.variants, self.config = suite, variants, config
        self.robot = robot
        self.models_dir, self.workers, self.quick = models_dir, workers, quick
        for env in suite.environments:
            file_name(env.name, f"suite {suite.name!r}: environment name")
            file_name(env.model_family, f"environment {env.name!r}: model_family")
        self.run_dir = inside(out_dir, suite.name + ("-quick" if quick else ""), "suite['name']")
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self.config_path = self.run_dir / CONFIG_FILE
        self.runs_path = self.run_dir / RUNS_FILE
        self.fingerprint = {"suite": suite.name, "suite_sha256": suite.digest(), **config.fingerprint()}
        # Read before this call writes or removes anything: the results it rewrites may be tracked
        # files, which would make the repository "dirty" by the time the header is written.
        self.commit = git_commit(short=True)
        self.old_header = self._previous_header(resume)
        if not resume:
            self.runs_path.unlink(missing_ok=True)
        self.notes: list[str] = []
        self.models = self._find_models()
        self.done = {run_key(r): r for r in (load_runs(self.run_dir) if resume else [])}
        self.started = time.time()
        self.header = self._new_header()
        self.deferred: dict[str, list[str]] = {}
        self.bar: Any = None

    # -- the folder ------------------------------------------------------------------------------

    def _previous_header(self, resume: bool) -> dict[str, Any]:
        """The header of the runs this call continues ({} when none); ValueError when they were
        made with other settings or problems."""
        if not resume or not self.config_path.is_file():
            return {}
        old = json.loads(self.config_path.read_text(encoding="utf-8"))
        if not self.runs_path.is_file():
            return {}
        if old.get("fingerprint") != self.fingerprint:
            raise ValueError(f"out_dir: {str(self.run_dir)!r} holds runs made with other settings or "
                             f"problems ({old.get('fingerprint')} vs {self.fingerprint}); pass "
                             "resume=False to start afresh or choose another out_dir")
        return old

    def _find_models(self) -> dict[tuple[str, str], tuple[str, str] | None]:
        """(planner, family) -> (model file, sha256) or None (noted: its variants are skipped)."""
        models: dict[tuple[str, str], tuple[str, str] | None] = {}
        for env in self.suite.environments:
            for vid in _env_variants(env, self.variants):
                v = VARIANTS[vid]
                if not v.neural or (v.planner, env.model_family) in models:
                    continue
                path = find_model(v.planner, env.model_family, self.models_dir)
                models[(v.planner, env.model_family)] = None if path is None else (str(path), sha256_file(path))
                if path is not None and self.config.sampler == "native" and not native_path(path).is_file():
                    raise ValueError(f"sampler: 'native' needs {native_path(path)} beside {path} (simpnet "
                                     "native MODEL.pt writes it); or use the 'torchscript' or 'auto' backend")
                if path is None:
                    where = f" in {self.models_dir}" if self.models_dir else ""
                    self.notes.append(f"{v.planner}: no model for the {env.model_family} family "
                                      f"({v.planner}-{env.model_family}.pt not found{where}); its "
                                      f"variants were skipped in the {env.model_family} environments")
        return models

    def _sampler_backend(self, model: tuple[str, str] | None) -> str:
        """The sampler backend of a neural job on ``model`` ("auto": native where its file is)."""
        if self.config.sampler != "auto":
            return self.config.sampler
        return "native" if model is not None and native_path(model[0]).is_file() else "torchscript"

    def _new_header(self) -> dict[str, Any]:
        return {"format": "simpnet.eval.config", "fingerprint": self.fingerprint,
                "config": asdict(self.config), "variants": self.variants, "workers": self.workers,
                "quick": self.quick,
                "models": {f"{p}-{fam}": m for (p, fam), m in self.models.items()}, "notes": self.notes,
                "host": socket.gethostname(), "platform": platform.platform(), "cpu": cpu_name(),
                "cpu_count": os.cpu_count(),
                "commit": self.commit,
                "started": time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(self.started)),
                "environments": [_env_meta(env) for env in self.suite.environments],
                "budget_fallback": []}

    def _merge_previous(self) -> None:
        """The folder's report covers every variant it holds: merge what earlier calls recorded."""
        old, header = self.old_header, self.header
        old_variants = [v for v in old.get("variants", []) if v in VARIANTS]
        header["variants"] = [v for v in VARIANTS if v in self.variants or v in old_variants]
        header["models"] = {**old.get("models", {}), **header["models"]}
        if not any(VARIANTS[v].budget == "simpnet-mean" for v in self.variants):
            header["budget_fallback"] = old.get("budget_fallback", [])

        def still_true(note: str) -> bool:
            for key, model in header["models"].items():
                planner, family = key.rsplit("-", 1)
                if note.startswith(f"{planner}: no model for the {family} family") and model is not None:
                    return False
            env = note.split(":", 1)[0]
            return not ("budget rule" in note and env not in header["budget_fallback"])

        self.notes += [n for n in old.get("notes", []) if n not in self.notes and still_true(n)]
        header["notes"] = self.notes

    def _write_header(self) -> None:
        atomic_write_text(self.config_path, json.dumps(self.header, indent=1) + "\n")

    # -- jobs ------------------------------------------------------------------------------------

    def options_for(self, env: Environment, vid: str) -> dict[str, Any]:
        """The planner options of variant ``vid``'s runs in ``env`` (beyond the time limit and
        seed): what its jobs pass to ``simpnet.plan`` and what their records' signature covers."""
        v, config = VARIANTS[vid], self.config
        options: dict[str, Any] = {"resolution": config.plan_resolution, **dict(v.options)}
        if v.neural:
            options["replan_resolutions"] = config.replan_resolutions()
            options["obstacles"] = network_boxes(env.query_set.scene).tolist()  # the paper's view
        if v.verify:
            options["verify_resolution"] = config.validate_resolution
        return options

    @staticmethod
    def wanted(vid: str, model_sha: str | None, time_limit: float, options: dict[str, Any]) -> tuple[Any, ...]:
        """The :func:`signature` a stored run of ``vid`` planned with ``options`` (see
        :meth:`options_for`) must have to be reused."""
        return (vid, VARIANTS[vid].planner, model_sha, round(float(time_limit), 12), options_digest(options))

    def jobs_for(self, env: Environment, vid: str, time_limit: float) -> tuple[list[Job], int]:
        """Jobs for the queries of (env, vid) not yet done with this signature, and their count."""
        v, config = VARIANTS[vid], self.config
        model = self.models.get((v.planner, env.model_family)) if v.neural else None
        if v.neural and model is None:
            return [], 0
        options = self.options_for(env, vid)
        want = self.wanted(vid, model[1] if model else None, time_limit, options)
        qs = env.query_set
        in_all = qs.in_all
        todo = [(i, qs.queries[i, 0].tolist(), qs.queries[i, 1].tolist(), bool(qs.hard[i]), bool(in_all[i]))
                for i in range(len(qs))
                if not ((env.name, i, vid) in self.done and signature(self.done[(env.name, i, vid)]) == want)]
        jobs = [Job(suite=self.suite.name, env=env.name, variant=vid, planner=v.planner,
                    time_limit=float(time_limit), options=options,
                    model=model[0] if model else None, model_sha=model[1] if model else None,
                    queries=todo[k:k + config.chunk_size], seed=config.seed,
                    validate_resolution=config.validate_resolution, budget=v.budget,
                    checker=config.checker, sampler=self._sampler_backend(model), robot=self.robot[0],
                    srdf=self.robot[1])
                for k in range(0, len(todo), config.chunk_size)]
        return jobs, len(todo)

    def budget_mean(self, env: Environment) -> float | None:
        """SIMPNet's mean planning time over ``env``'s uniform sample (the paper's rule: its
        queries, not the hard ones added after them) from runs of the current model, once all of
        the environment's runs are done."""
        model = self.models.get((BUDGET_PLANNER, env.model_family))
        if model is None:  # SIMPNet not asked for in this call: the model of its stored runs
            path = find_model(BUDGET_PLANNER, env.model_family, self.models_dir)
            model = (None, sha256_file(path) if path is not None else None)
        want = self.wanted(BUDGET_PLANNER, model[1], self.config.neural_time_limit,
                           self.options_for(env, BUDGET_PLANNER))
        keys = [(env.name, i, BUDGET_PLANNER) for i in range(len(env))]
        done = [k for k in keys if k in self.done and signature(self.done[k]) == want]
        if not done or len(done) < len(env):
            return None
        in_all = env.query_set.in_all
        times = [self.done[k]["planning_time"] for k in done if in_all[k[1]]]
        return max(self.config.min_budget, float(np.mean(times)))

    def schedule(self) -> tuple[list[Job], int]:
        """The jobs that can start now, SIMPNet's first, and the number of plans to do (budget-
        rule ones estimated). Budget-rule variants wait in ``deferred`` for SIMPNet's time, or
        get the fixed budget (with a note) where SIMPNet does not run."""
        ready: list[Job] = []
        total = 0
        for env in self.suite.environments:
            for vid in _env_variants(env, self.variants):
                v = VARIANTS[vid]
                if v.budget == "simpnet-mean":
                    self.deferred.setdefault(env.name, []).append(vid)
                    continue
                jobs, n = self.jobs_for(env, vid, self.config.time_limit(v))
                ready.extend(jobs)
                total += n
        ready.sort(key=lambda j: j.variant != BUDGET_PLANNER)
        runs_budget_planner = BUDGET_PLANNER in self.variants
        for env_name, vids in list(self.deferred.items()):
            env = self.suite.environment(env_name)
            if self.budget_mean(env) is not None:  # SIMPNet's runs here are already in the folder
                continue
            if not runs_budget_planner or self.models.get((BUDGET_PLANNER, env.model_family)) is None:
                self.header["budget_fallback"].append(env_name)
                self.notes.append(f"{env_name}: SIMPNet did not run, so the budget rule had no time; "
                                  f"{', '.join(vids)} got the fixed budget ({self.config.fixed_budget:g} s)")
                for vid in vids:
                    jobs, n = self.jobs_for(env, vid, self.config.fixed_budget)
                    ready.extend(jobs)
                    total += n
                del self.deferred[env_name]
        for env_name, vids in self.deferred.items():  # an upper bound, corrected when submitted
            total += len(vids) * len(self.suite.environment(env_name))
        return ready, total

    def release(self) -> list[Job]:
        """Budget-rule jobs of environments whose SIMPNet runs are all done."""
        out = []
        for env_name in list(self.deferred):
            env = self.suite.environment(env_name)
            limit = self.budget_mean(env)
            if limit is None:
                continue
            for vid in self.deferred.pop(env_name):
                jobs, n = self.jobs_for(env, vid, limit)
                out.extend(jobs)
                if self.bar is not None:
                    self.bar.total -= len(env) - n
                    self.bar.refresh()
        return out

    # -- the run ---------------------------------------------------------------------------------

    def execute(self, progress: bool, backend: str) -> None:
        """Plan every job, appending each job's records to ``runs.jsonl`` as it returns; the
        header is written before (so an interrupted run resumes) and after."""
        ready, total = self.schedule()
        self._merge_previous()
        self._write_header()
        if progress:
            from tqdm import tqdm  # noqa: PLC0415 - only for the bar

            self.bar = tqdm(total=total, unit="plan", desc=f"eval {self.run_dir.name}", dynamic_ncols=True)
        scenes = {env.name: env.query_set.scene.to_dict() for env in self.suite.environments}
        drop_torn_tail(self.runs_path)
        try:
            with open(self.runs_path, "a", encoding="utf-8") as out:
                for _, records in self._results(ready, scenes, backend):
                    write_records(out, records)
                    self.done.update((run_key(r), r) for r in records)
                    if self.bar is not None:
                        self.bar.update(len(records))
        finally:
            if self.bar is not None:
                self.bar.close()
        if self.deferred:  # SIMPNet runs ended in errors for an environment (cannot happen normally)
            raise RuntimeError(f"eval: budget-rule runs never started for {sorted(self.deferred)}")
        now = time.time()
        self.header.update(finished=time.strftime("%Y-%m-%d %H:%M:%S"), last_run_seconds=now - self.started)
        self.header["invocations"] = self.old_header.get("invocations", []) + [
            {"started": self.header["started"], "seconds": now - self.started, "workers": self.workers,
             "variants": self.variants}]
        self._write_header()

    def _results(self, ready: list[Job], scenes: dict[str, Any],
                 backend: str) -> Iterable[tuple[Job, list[dict[str, Any]]]]:
        if backend == "ray":
            return _pool.ray_jobs(job_runner.run_job_in, ready, self.workers, shared=scenes,
                                  follow_up=self.release)
        if self.workers <= 1:
            return _serial_results(ready, scenes, self.release)
        return _pool.run_jobs(job_runner.run_job, ready, self.workers, initializer=job_runner.init_worker,
                              initargs=(scenes,), follow_up=self.release)


def _serial_results(ready: list[Job], scenes: dict[str, Any],
                    follow_up: Any) -> Iterator[tuple[Job, list[dict[str, Any]]]]:
    """The jobs run in this process, as ``_pool.run_jobs`` runs them in workers."""
    threads = None
    if any(job.model for job in ready):  # TorchSampler(num_threads=1) is process-wide
        import torch  # noqa: PLC0415 - only when a model runs

        threads = torch.get_num_threads()
    saved = job_runner.swap_state({})
    job_runner.init_state(scenes)
    try:
        queue = list(ready)
        while True:
            queue.extend(follow_up())
            if not queue:
                return
            job = queue.pop(0)
            yield job, job_runner.run_job(job)
    finally:
        job_runner.swap_state(saved)
        if threads is not None:
            import torch  # noqa: PLC0415

            torch.set_num_threads(threads)


def _env_meta(env: Environment) -> dict[str, Any]:
    return {"name": env.name, "family": env.family, "seen": env.seen, "n_objects": env.n_objects,
            "model_family": env.model_family, "tables": list(env.tables),
            "planners": None if env.planners is None else list(env.planners),
            "n_queries": len(env), "n_all": int(np.sum(env.query_set.in_all)),
            "n_hard": int(np.sum(env.query_set.hard)),
            "workspace_seed": env.query_set.seed, "query_seed": env.query_set.query_seed}
