"""The ``simpnet`` command line (typer; the one CLI framework of the package).

Errors a user can fix (a bad argument, a missing file, a file that would be overwritten) print
``error: <message>`` and exit with status 2; ``simpnet --debug ...`` shows the traceback
instead. DDP training runs the same command under torchrun:
``torchrun --standalone --nproc_per_node=N -m simpnet.cli train CONFIG``.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any, Callable, List, Optional

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="SIMPNet: learned and classical motion planning for robot arms.")
_STATE = {"debug": False}


@app.callback()
def _options(debug: bool = typer.Option(False, "--debug", help="Show tracebacks of errors.")) -> None:
    _STATE["debug"] = debug


def _writable(path: Path, force: bool, option: str) -> Path:
    """``path`` when a command may write there: its folder exists and, unless ``force``, the file
    does not (checked before the work, so nothing is computed only to be refused)."""
    if path.is_dir():
        raise ValueError(f"{option}: {str(path)!r} is a folder; expected a file path")
    if not path.parent.is_dir():
        raise FileNotFoundError(f"{option}: the folder {str(path.parent)!r} does not exist")
    if path.exists() and not force:
        raise FileExistsError(f"{option}: {str(path)!r} exists; pass --force to overwrite it")
    return path


_ROBOT_HELP = "The robot: a URDF file or a shipped robot (ur5e, panda); default the UR5e."
_CHECKER_HELP = ("Collision backend: spheres (fast; FCL's verdicts) | cover (the spheres alone, faster still; "
                 "conservative: rejects some states FCL calls valid) | fcl (exact, slowest).")
_SRDF_HELP = "The robot's SRDF (its disable_collisions pairs); default: computed from the URDF."


def _robot_option() -> Any:
    return typer.Option(None, "--robot", metavar="URDF", help=_ROBOT_HELP)


def _srdf_option() -> Any:
    return typer.Option(None, "--srdf", help=_SRDF_HELP)


def _robot(urdf: Optional[str], srdf: Optional[Path]) -> Any:
    """The robot of --robot/--srdf (simpnet.robot_spec.load_robot; the UR5e by default)."""
    from simpnet.robot_spec import load_robot

    return load_robot(urdf, srdf, argument="--robot")


def _rank0() -> bool:
    return int(os.environ.get("RANK", "0")) == 0


def _resumable(run: Callable[[], Any], what: str) -> Any:
    """``run()``; Ctrl-C (the library has stopped its workers and kept what was finished) ends
    the command with status 130 and one line saying so."""
    try:
        return run()
    except KeyboardInterrupt:
        typer.echo(f"interrupted: the finished {what} are kept; rerun the same command to continue",
                   err=True)
        raise typer.Exit(130) from None


@app.command()
def demo(seed: int = typer.Option(1000, help="Workspace seed (an unseen complex workspace)."),
         out: Path = typer.Option(Path("demo_output"), help="Folder for the pictures and paths."),
         time_limit: float = typer.Option(5.0, help="Per-planner time limit (s)."),
         pictures: bool = typer.Option(True, help="Write pictures of the plans."),
         queries: int = typer.Option(10, min=1, help="Hard queries to plan."),
         checker: str = typer.Option("spheres", help=_CHECKER_HELP),
         robot_urdf: Optional[str] = _robot_option(),
         srdf: Optional[Path] = _srdf_option(),
         model: Optional[Path] = typer.Option(None, help="SIMPNet sampler file (default the shipped "
                                              "UR5e model; another robot needs its own).")) -> None:
    """Plan hard queries in an unseen complex workspace: SIMPNet (pure and hybrid) vs RRTConnect."""
    from simpnet.demo import run_demo

    robot = _robot(robot_urdf, srdf) if robot_urdf or srdf else None
    raise typer.Exit(run_demo(seed=seed, out=out, time_limit=time_limit, pictures=pictures, queries=queries,
                              echo=typer.echo, checker=checker, robot=robot, model=model))


@app.command()
def collect(out: Path = typer.Option(Path("data/oracle"), help="Data set folder."),
            families: List[str] = typer.Option(["simple", "complex"], "--family", help="Families (repeat)."),
            workspaces_: int = typer.Option(10, "--workspaces", help="Training workspaces per family (seeds 0..n-1, n <= 1000; the default ten are the paper's seen ones)."),
            paths: int = typer.Option(1000, help="Paths per workspace."),
            shard_size: int = typer.Option(50, help="Paths per shard file."),
            planner: str = typer.Option("rrt-star", help="Oracle planner."),
            min_iterations: Optional[int] = typer.Option(None, help="Oracle: stop once solved after this many iterations (default: OracleConfig)."),
            max_iterations: Optional[int] = typer.Option(None, help="Oracle: iteration cap per query (default: OracleConfig)."),
            time_limit: float = typer.Option(None, help="Oracle wall-clock cap per query (s)."),
            simplify: bool = typer.Option(True, help="Simplify oracle paths."),
            checker: str = typer.Option("spheres", help="Oracle collision backend. " + _CHECKER_HELP),
            seed: int = typer.Option(0, help="Data set seed."),
            workers: Optional[int] = typer.Option(None, help="Worker processes (default: all cores)."),
            backend: str = typer.Option("process", help="process | serial | ray (RAY_ADDRESS joins a cluster)."),
            overwrite: bool = typer.Option(False, help="Replace a data set collected with other settings."),
            learner: Optional[Path] = typer.Option(None, help="DAgger: a model file; each query is planned "
                                                   "by it first (pure neural, paper mode) and only its "
                                                   "failures get oracle paths. --paths then counts queries."),
            learner_time_limit: float = typer.Option(5.0, help="DAgger: the model's time limit per query (s)."),
            learner_anytime: bool = typer.Option(False, help="DAgger: plan anytime, not in paper mode."),
            learner_encoder_dropout: bool = typer.Option(
                True, "--learner-encoder-dropout/--learner-no-encoder-dropout",
                help="DAgger: the model's obstacle encoder with dropout (the paper's sampler, the default) or "
                "without (simpnet.plan's default)."),
            robot_urdf: Optional[str] = _robot_option(),
            srdf: Optional[Path] = _srdf_option()) -> None:
    """Collect the oracle training data set (sharded, resumable: rerun to continue)."""
    from simpnet.data.collect import CollectConfig, OracleConfig, collect as run_collect
    from simpnet.data.dagger import LearnerConfig

    defaults = OracleConfig()
    oracle = OracleConfig(planner=planner,
                          min_iterations=min_iterations if min_iterations is not None else defaults.min_iterations,
                          max_iterations=max_iterations if max_iterations is not None else defaults.max_iterations,
                          time_limit=time_limit if time_limit is not None else defaults.time_limit,
                          simplify=simplify, checker=checker)
    config = CollectConfig(families=tuple(families), workspace_seeds=tuple(range(workspaces_)),
                           paths_per_workspace=paths, shard_size=shard_size, seed=seed, oracle=oracle,
                           robot=robot_urdf or "", srdf=str(srdf) if srdf else "",
                           learner=LearnerConfig(str(learner) if learner else "", learner_time_limit,
                                                 learner_anytime, learner_encoder_dropout))
    manifest = _resumable(lambda: run_collect(config, out, workers=workers, backend=backend,
                                              overwrite=overwrite), "shards")
    typer.echo(f"{manifest['paths']} paths in {len(manifest['shards'])} shards at {out} "
               f"({manifest['last_run_seconds']:.1f} s this run)")
    if learner:
        typer.echo(f"learner: {manifest['learner_failures']} of {manifest['learner_queries']} queries failed")


@app.command()
def plan(start: str = typer.Option(..., help="Start configuration: comma-separated radians."),
         goal: str = typer.Option(..., help="Goal configuration: comma-separated radians."),
         scene: Optional[Path] = typer.Option(None, help="Scene JSON (else --family/--seed)."),
         family: str = typer.Option("complex", help="Workspace family when no --scene."),
         seed: int = typer.Option(1000, help="Workspace seed when no --scene."),
         planner: str = typer.Option("rrt-connect", help="Planner name (see simpnet.PLANNERS)."),
         model: Optional[Path] = typer.Option(None, help="Model file for a neural planner."),
         time_limit: float = typer.Option(5.0, help="Time limit (s)."),
         plan_seed: Optional[int] = typer.Option(None, "--plan-seed", help="Planner seed."),
         output: Optional[Path] = typer.Option(None, help="Write the path: .json or .csv."),
         picture: Optional[Path] = typer.Option(None, help="Write a picture of the plan (.png)."),
         trajectory: Optional[Path] = typer.Option(None, help="Write the time-optimal trajectory (.csv: "
                                                   "t, q, qd, qdd per joint; URDF velocity limits, "
                                                   "see simpnet.trajectory)."),
         force: bool = typer.Option(False, help="Overwrite --output / --picture / --trajectory if they exist."),
         fallback: bool = typer.Option(False, help="Neural planners: finish with the classical "
                                       "fallback when the network's path fails (hybrid)."),
         anytime: bool = typer.Option(False, help="Neural planners: restart until --time-limit instead of "
                                      "stopping after the paper's replanning rounds."),
         fallback_after: Optional[float] = typer.Option(
             None, help="With --fallback --anytime: seconds before the fallback joins anything (restarts "
             "are the network's alone until then; README: 0.05)."),
         verify_resolution: Optional[float] = typer.Option(
             None, help="Neural planners: also hold the path to this finer check (rad, e.g. 0.002): "
             "failing segments go to the --fallback, or the plan fails (restarts with --anytime)."),
         corner_cuts: Optional[int] = typer.Option(
             None, help="Neural planners: corner-cutting halvings of the path (0: off, the paper's lazy "
             "contraction alone; default 3, README \"corner cutting\")."),
         shortcut_rounds: Optional[int] = typer.Option(
             None, help="Neural planners: rounds of OMPL's shortcutting on the sphere cover (0: off, the "
             "paper's algorithm; default 1, README \"shortcutting\")."),
         encoder_dropout: Optional[bool] = typer.Option(
             None, "--encoder-dropout/--no-encoder-dropout",
             help="Neural planners: dropout in the sampler's obstacle encoder too (the paper's sampler) or not "
             "(the encoder computed once per plan; the default where the model has an encoder, README "
             "\"encoder dropout\")."),
         checker: str = typer.Option("spheres", help=_CHECKER_HELP),
         robot_urdf: Optional[str] = _robot_option(),
         srdf: Optional[Path] = _srdf_option()) -> None:
    """Plan one query and print (or save) the result."""
    import numpy as np

    import simpnet
    from simpnet import workspaces

    for target, option in ((output, "--output"), (picture, "--picture"), (trajectory, "--trajectory")):
        if target is not None:
            _writable(target, force, option)

    def parse(text: str, name: str) -> np.ndarray:
        try:
            return np.array([float(v) for v in text.split(",")])
        except ValueError:
            raise typer.BadParameter(f"expected comma-separated numbers, got {text!r}", param_hint=name)

    neural = simpnet.planners.spec(planner).neural
    # The neural planners' options this call sets (a flag off, an option left out: the planner's
    # default), in the order they are checked.
    given = {name: value for name, value in (
        ("fallback", fallback or None), ("anytime", anytime or None), ("fallback_after", fallback_after),
        ("verify_resolution", verify_resolution), ("corner_cuts", corner_cuts),
        ("shortcut_rounds", shortcut_rounds), ("encoder_dropout", encoder_dropout)) if value is not None}
    for name in given:
        flag = "--" + name.replace("_", "-")
        if name == "fallback_after":
            if not (fallback and anytime):
                raise ValueError("--fallback-after: only with --fallback and --anytime (the anytime hybrid's wait)")
        elif not neural:
            raise ValueError(f"{flag}: only for the neural planners; {planner!r} is classical")
    world = simpnet.Scene.load(scene) if scene else workspaces.generate(family, seed)
    # A generated workspace is the paper's: its network does not see the furniture.
    seen = {"obstacles": workspaces.network_boxes(world)} if neural and not scene else {}
    robot = _robot(robot_urdf, srdf)
    checking = simpnet.CollisionChecker(robot, world, backend=checker)
    result = simpnet.plan(parse(start, "--start"), parse(goal, "--goal"), checking, planner=planner,
                          model=str(model) if model else None, time_limit=time_limit,
                          seed=plan_seed, **seen, **given)
    summary = {"status": result.status, "planning_time": result.planning_time, "cost": result.cost,
               "waypoints": len(result.path), "stats": result.stats}
    typer.echo(json.dumps(summary, indent=1))
    if output and result.success:
        if output.suffix == ".csv":
            np.savetxt(output, result.path, delimiter=",", header=",".join(robot.joint_names))
        else:
            output.write_text(json.dumps(dict(summary, path=result.path.tolist()), indent=1))
    if trajectory and result.success:
        timed = result.trajectory()
        timed.save_csv(trajectory, robot.joint_names)
        typer.echo(f"wrote {trajectory}: {len(timed.t)} samples over {timed.duration:.3f} s")
    if picture and result.success:
        from simpnet import viz

        viz.plot_plan(world, result.path, picture, robot=robot)
    raise typer.Exit(0 if result.success else 1)


@app.command()
def train(config: Optional[Path] = typer.Argument(None, help="TOML training config (configs/*.toml); "
                                                               "optional with --smoke."),
          smoke: bool = typer.Option(False, help="A tiny run (seconds), e.g. for CI."),
          out_dir: Optional[Path] = typer.Option(None, help="Output folder (default: the config's out_dir)."),
          device: Optional[str] = typer.Option(None, help="auto | cpu | cuda | cuda:N."),
          export_to: Optional[Path] = typer.Option(None, "--export", help="Also export the best checkpoint here."),
          force: bool = typer.Option(False, help="Let --export replace an existing sampler file."),
          data: Optional[Path] = typer.Option(None, help="Data set folder (simpnet collect --out); "
                                              "overrides the config's data.root."),
          robot_urdf: Optional[str] = typer.Option(None, "--robot", metavar="URDF",
                                                   help="The robot (a URDF file or ur5e, panda); "
                                                   "default the robot the data set records. "
                                                   "Networks are sized from its joints.")) -> None:
    """Train a sampler network; prints a JSON summary (runs unchanged under torchrun for DDP)."""
    from simpnet.learn import Config, export as export_model, train as run_train
    from simpnet.learn.config import as_config
    from simpnet.learn.export import check_export_target

    if config is None and not smoke:
        raise ValueError("config: a TOML training config is required (or --smoke)")
    settings = as_config(config if config is not None else Config())
    if data is not None or robot_urdf is not None:
        settings = settings.replace(data={**({"root": str(data)} if data is not None else {}),
                                          **({"robot": robot_urdf} if robot_urdf is not None else {})})
    if export_to is not None and _rank0():
        # Refused before training, not after: never over a checkpoint, only over a sampler with --force.
        check_export_target(Path(out_dir or ".") / "best.pt", export_to, overwrite=force)
    result = run_train(settings, smoke=smoke, out_dir=out_dir, device=device)
    if _rank0():
        summary = {"out_dir": str(result.out_dir), "best_epoch": result.best_epoch,
                   "best_val_loss": result.best_val_loss, "epochs_run": result.epochs_run,
                   "stopped_early": result.stopped_early, "samples_per_s": round(result.samples_per_s, 1),
                   "n_train": result.n_train, "n_val": result.n_val, "world_size": result.world_size,
                   "best_checkpoint": str(result.best_checkpoint)}
        if export_to is not None:
            summary["exported"] = str(export_model(result.best_checkpoint, export_to, overwrite=force))
        typer.echo(json.dumps(summary))


@app.command()
def export(checkpoint: Path = typer.Argument(..., help="A training checkpoint (best.pt)."),
           out: Path = typer.Argument(..., help="The sampler file to write (.pt)."),
           force: bool = typer.Option(False, help="Replace an existing sampler file.")) -> None:
    """Export a checkpoint as a TorchScript sampler (parity-checked; never over a non-sampler)."""
    from simpnet.learn import export as export_model

    typer.echo(f"exported {export_model(checkpoint, out, overwrite=force)}")


@app.command()
def native(models: List[Path] = typer.Argument(..., help="TorchScript sampler files (.pt) written by simpnet export.")) -> None:
    """Write the native engine's file (.simpnet) beside each sampler file."""
    from simpnet.learn.native import convert

    for model in models:
        typer.echo(convert(model))


@app.command()
def show(path_file: Optional[Path] = typer.Argument(None, help="A path file: plan --output JSON/CSV or demo.json."),
         output: Optional[Path] = typer.Option(None, help=".png, .gif, .mp4 or .html; none = the 3D viewer."),
         scene: Optional[Path] = typer.Option(None, help="Scene JSON (else --family/--seed)."),
         family: str = typer.Option("complex", help="Workspace family when no --scene."),
         seed: int = typer.Option(1000, help="Workspace seed when no --scene."),
         planner: Optional[str] = typer.Option(None, help="Which plan of a demo.json."),
         host: str = typer.Option("127.0.0.1", help="Viewer address."),
         port: int = typer.Option(8080, help="Viewer port."),
         spheres: bool = typer.Option(False, help="Draw the robot's collision spheres, not its primitives."),
         trajectory: Optional[Path] = typer.Option(None, help="Plot a trajectory CSV (plan --trajectory) to --output .png."),
         robot_urdf: Optional[str] = _robot_option(),
         srdf: Optional[Path] = _srdf_option()) -> None:
    """Draw a plan (picture, animation, standalone HTML) or open the interactive viewer; or plot
    a timed trajectory (--trajectory)."""
    import simpnet
    from simpnet import viz, workspaces

    if trajectory is not None:
        from simpnet.trajectory import Trajectory

        if output is None or output.suffix.lower() != ".png" or path_file is not None:
            raise ValueError("--trajectory: expected --output FILE.png and no path file")
        timed, names = Trajectory.load_csv(trajectory)
        typer.echo(f"wrote {viz.plot_trajectory(timed, output, joint_names=names, title=trajectory.name)}")
        return

    world = simpnet.Scene.load(scene) if scene else workspaces.generate(family, seed)
    path = viz.load_path(path_file, planner=planner) if path_file else None
    written = viz.show(world, path, output, host=host, port=port, robot=_robot(robot_urdf, srdf),
                       geometry="spheres" if spheres else "primitives")
    if written is not None:
        typer.echo(f"wrote {written}")


@app.command(name="eval")
def evaluate(suite: str = typer.Option("paper", help="paper | obstacles | extended | a suite .json."),
             quick: bool = typer.Option(False, help="5 queries per environment, few planners."),
             planners: Optional[List[str]] = typer.Option(None, "--planner", help="Variant (repeat); default all."),
             out: Path = typer.Option(Path("results"), help="Results root."),
             workers: Optional[int] = typer.Option(None, help="Worker processes (default: all cores)."),
             backend: str = typer.Option("process", help="process | ray (RAY_ADDRESS joins a cluster)."),
             models: Optional[Path] = typer.Option(None, help="Folder of <planner>-<family>.pt models."),
             resume: bool = typer.Option(True, help="Reuse the runs already in the folder."),
             progress: bool = typer.Option(True, help="A progress bar on stderr."),
             plan_resolution: Optional[float] = typer.Option(None, help="Planning resolution (rad)."),
             validate_resolution: Optional[float] = typer.Option(None, help="Re-check resolution (rad)."),
             neural_time_limit: Optional[float] = typer.Option(None, help="Neural time limit (s)."),
             fixed_budget: Optional[float] = typer.Option(None, help="Fixed classical budget (s)."),
             seed: Optional[int] = typer.Option(None, help="Base seed of every plan."),
             checker: str = typer.Option("spheres", help="Collision backend of every planner and the re-check. " + _CHECKER_HELP),
             sampler_backend: str = typer.Option("auto", help="Neural planners' sampler: auto (native where the model's .simpnet file is) | native | torchscript."),
             anytime: bool = typer.Option(False, help="Also run SIMPNet in anytime mode (simpnet-anytime) and the anytime hybrid with the library's defaults (simpnet-anytime-hybrid)."),
             doc: Optional[Path] = typer.Option(None, help="Also write the results document here."),
             make_suites: Optional[Path] = typer.Option(None, metavar="DIR",
                                                        help="Write the suite files to DIR and exit."),
             robot_urdf: Optional[str] = typer.Option(None, "--robot", metavar="URDF",
                                                      help=_ROBOT_HELP + " Another robot's suite is built "
                                                      "for it (<suite>-<robot>); --models must hold its models."),
             srdf: Optional[Path] = _srdf_option()) -> None:
    """Run the paper's evaluation protocol; write tables, JSON, OMPL logs and figures."""
    from simpnet import eval as evaluation

    if make_suites is not None:
        for path in evaluation.make_suites(make_suites):
            typer.echo(path)
        return
    given = {"plan_resolution": plan_resolution, "validate_resolution": validate_resolution,
             "checker": checker, "sampler": sampler_backend,
             "neural_time_limit": neural_time_limit, "fixed_budget": fixed_budget, "seed": seed}
    config = evaluation.EvalConfig(**{k: v for k, v in given.items() if v is not None})
    run_dir = _resumable(lambda: evaluation.run_eval(
        suite, quick=quick, planners=planners or None, out_dir=out, workers=workers, models_dir=models,
        resume=resume, progress=progress, config=config, backend=backend, robot=robot_urdf,
        srdf=srdf, anytime=anytime), "runs")
    if doc is not None:
        import shlex

        command = "simpnet eval " + " ".join(shlex.quote(a) for a in sys.argv[2:])
        evaluation.write_results_doc([run_dir], doc, command=command)
    typer.echo((run_dir / "tables.md").read_text(encoding="utf-8"))
    typer.echo(f"results: {run_dir}")


@app.command()
def bench(planners: List[str] = typer.Option(["simpnet", "rrt-connect"], "--planner", help="Planners (repeat)."),
          families: List[str] = typer.Option(["simple", "complex"], "--family", help="Families (repeat)."),
          queries: int = typer.Option(20, help="Queries per workspace."),
          time_limit: float = typer.Option(5.0, help="Time limit per plan (s)."),
          out: Optional[Path] = typer.Option(None, help="Output: JSON (default bench_planners.json), "
                                                  "with --moveit the OMPL log (default moveit.log)."),
          force: bool = typer.Option(False, help="Overwrite --out if it exists."),
          checker: str = typer.Option("spheres", help=_CHECKER_HELP),
          moveit: Optional[Path] = typer.Option(None, metavar="DIR",
                                                help="Plan the MoveIt problems in DIR instead: "
                                                     "sceneNNNN.yaml + requestNNNN.yaml pairs "
                                                     "(see simpnet.moveit_bench); writes an OMPL log."),
          robot_urdf: Optional[Path] = typer.Option(None, "--robot", help="With --moveit: the robot's URDF (default the UR5e)."),
          srdf: Optional[Path] = typer.Option(None, help="With --moveit: the robot's SRDF (self-collision pairs)."),
          planning_frame: Optional[str] = typer.Option(None, help="With --moveit: a frame id accepted "
                                                       "besides world (default the robot's base link).")) -> None:
    """End-to-end planner benchmark on seeded unseen workspaces (JSON out), or on MoveIt problems."""
    if moveit is not None:
        from simpnet.moveit_bench import run_moveit_bench

        log = _writable(out or Path("moveit.log"), force, "--out")
        robot = _robot(str(robot_urdf) if robot_urdf else None, srdf)
        records = run_moveit_bench(moveit, planners, robot, out=log, time_limit=time_limit,
                                   planning_frame=planning_frame, backend=checker)
        solved = sum(r["solved"] for r in records)
        typer.echo(f"wrote {log}: {len(records)} runs, {solved} solved")
        return
    if robot_urdf is not None or srdf is not None or planning_frame is not None:
        raise ValueError("--robot, --srdf, --planning-frame: only with --moveit")
    import logging

    from simpnet.bench import run_bench

    out = _writable(out or Path("bench_planners.json"), force, "--out")
    logging.basicConfig(level=logging.INFO, format="%(message)s")  # each planner's figures as done
    report = run_bench(planners, families, queries=queries, time_limit=time_limit, out=out,
                       checker=checker)
    typer.echo(f"wrote {out} (peak RSS {report['peak_rss_mib']:.0f} MiB)")


def main() -> None:
    """The console script: runs the app; a user error prints one line and exits 2."""
    try:
        app()
    except (ValueError, FileNotFoundError, FileExistsError) as err:
        if _STATE["debug"]:
            raise
        typer.echo(f"error: {err}", err=True)
        raise SystemExit(2) from None


if __name__ == "__main__":
    main()
