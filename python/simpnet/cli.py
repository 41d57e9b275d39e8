"""The ``simpnet`` command line."""

from __future__ import annotations

import json
from pathlib import Path
from typing import List, Optional

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="SIMPNet: learned and classical motion planning for robot arms.")


@app.command()
def demo(seed: int = typer.Option(1000, help="Workspace seed (an unseen complex workspace)."),
         out: Path = typer.Option(Path("demo_output"), help="Folder for the pictures and paths."),
         time_limit: float = typer.Option(5.0, help="Per-planner time limit (s)."),
         pictures: bool = typer.Option(True, help="Write pictures of the plans."),
         queries: int = typer.Option(10, min=1, help="Hard queries to plan.")) -> None:
    """Plan hard queries in an unseen complex workspace: SIMPNet (pure and hybrid) vs RRTConnect."""
    from simpnet.demo import run_demo

    raise typer.Exit(run_demo(seed=seed, out=out, time_limit=time_limit, pictures=pictures, queries=queries))


@app.command()
def collect(out: Path = typer.Option(Path("data/oracle"), help="Data set folder."),
            families: List[str] = typer.Option(["simple", "complex"], "--family", help="Families (repeat)."),
            workspaces_: int = typer.Option(10, "--workspaces", help="Seen workspaces per family (seeds 0..n-1)."),
            paths: int = typer.Option(1000, help="Paths per workspace."),
            shard_size: int = typer.Option(50, help="Paths per shard file."),
            planner: str = typer.Option("rrt-star", help="Oracle planner."),
            min_iterations: Optional[int] = typer.Option(None, help="Oracle: stop once solved after this many iterations (default: OracleConfig)."),
            max_iterations: Optional[int] = typer.Option(None, help="Oracle: iteration cap per query (default: OracleConfig)."),
            time_limit: float = typer.Option(None, help="Oracle wall-clock cap per query (s)."),
            simplify: bool = typer.Option(True, help="Simplify oracle paths."),
            seed: int = typer.Option(0, help="Data set seed."),
            workers: Optional[int] = typer.Option(None, help="Worker processes (default: all cores)."),
            backend: str = typer.Option("process", help="process | serial | ray (RAY_ADDRESS joins a cluster)."),
            overwrite: bool = typer.Option(False, help="Replace a data set collected with other settings.")) -> None:
    """Collect the oracle training data set (sharded, resumable: rerun to continue)."""
    from simpnet.data.collect import CollectConfig, OracleConfig, collect as run_collect

    defaults = OracleConfig()
    oracle = OracleConfig(planner=planner,
                          min_iterations=min_iterations if min_iterations is not None else defaults.min_iterations,
                          max_iterations=max_iterations if max_iterations is not None else defaults.max_iterations,
                          time_limit=time_limit if time_limit is not None else defaults.time_limit,
                          simplify=simplify)
    config = CollectConfig(families=tuple(families), workspace_seeds=tuple(range(workspaces_)),
                           paths_per_workspace=paths, shard_size=shard_size, seed=seed, oracle=oracle)
    manifest = run_collect(config, out, workers=workers, backend=backend, overwrite=overwrite)
    typer.echo(f"{manifest['paths']} paths in {len(manifest['shards'])} shards at {out} "
               f"({manifest['last_run_seconds']:.1f} s this run)")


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
         picture: Optional[Path] = typer.Option(None, help="Write a picture of the plan (.png).")) -> None:
    """Plan one query and print (or save) the result."""
    import numpy as np

    import simpnet
    from simpnet import workspaces

    def parse(text: str, name: str) -> np.ndarray:
        try:
            return np.array([float(v) for v in text.split(",")])
        except ValueError:
            raise typer.BadParameter(f"expected comma-separated numbers, got {text!r}", param_hint=name)

    world = simpnet.Scene.load(scene) if scene else workspaces.generate(family, seed)
    result = simpnet.plan(parse(start, "--start"), parse(goal, "--goal"), world, planner=planner,
                          model=str(model) if model else None, time_limit=time_limit, seed=plan_seed)
    summary = {"status": result.status, "planning_time": result.planning_time, "cost": result.cost,
               "waypoints": len(result.path), "stats": result.stats}
    typer.echo(json.dumps(summary, indent=1))
    if output and result.success:
        if output.suffix == ".csv":
            np.savetxt(output, result.path, delimiter=",", header=",".join(simpnet.Robot.ur5e().joint_names))
        else:
            output.write_text(json.dumps(dict(summary, path=result.path.tolist()), indent=1))
    if picture and result.success:
        from simpnet import viz

        viz.plot_plan(world, result.path, picture)
    raise typer.Exit(0 if result.success else 1)


@app.command()
def train(config: Path = typer.Argument(..., help="TOML training config (configs/*.toml)."),
          smoke: bool = typer.Option(False, help="A tiny run (seconds), e.g. for CI."),
          out_dir: Optional[Path] = typer.Option(None, help="Output folder (default: the config's out_dir)."),
          device: Optional[str] = typer.Option(None, help="auto | cpu | cuda | cuda:N."),
          export_to: Optional[Path] = typer.Option(None, "--export", help="Also export the best checkpoint here.")) -> None:
    """Train a sampler network (also runs unchanged under torchrun for DDP)."""
    from simpnet.learn import export as export_model, train as run_train

    result = run_train(config, smoke=smoke, out_dir=out_dir, device=device)
    typer.echo(f"best epoch {result.best_epoch}: validation loss {result.best_val_loss:.5f}; "
               f"{result.epochs_run} epochs, {result.samples_per_s:.0f} samples/s; "
               f"checkpoint {result.best_checkpoint}")
    if export_to is not None and result.world_size >= 1:
        import os

        if int(os.environ.get("RANK", "0")) == 0:
            typer.echo(f"exported {export_model(result.best_checkpoint, export_to)}")


@app.command()
def export(checkpoint: Path = typer.Argument(..., help="A training checkpoint (best.pt)."),
           out: Path = typer.Argument(..., help="The sampler file to write (.pt).")) -> None:
    """Export a checkpoint as a TorchScript sampler (with a parity check)."""
    from simpnet.learn import export as export_model

    typer.echo(f"exported {export_model(checkpoint, out)}")


@app.command()
def show(path_file: Optional[Path] = typer.Argument(None, help="A path file: plan --output JSON/CSV or demo.json."),
         output: Optional[Path] = typer.Option(None, help=".png, .gif, .mp4 or .html; none = the 3D viewer."),
         scene: Optional[Path] = typer.Option(None, help="Scene JSON (else --family/--seed)."),
         family: str = typer.Option("complex", help="Workspace family when no --scene."),
         seed: int = typer.Option(1000, help="Workspace seed when no --scene."),
         planner: Optional[str] = typer.Option(None, help="Which plan of a demo.json."),
         host: str = typer.Option("127.0.0.1", help="Viewer address."),
         port: int = typer.Option(8080, help="Viewer port.")) -> None:
    """Draw a plan (picture, animation, standalone HTML) or open the interactive viewer."""
    import simpnet
    from simpnet import viz, workspaces

    world = simpnet.Scene.load(scene) if scene else workspaces.generate(family, seed)
    path = viz.load_path(path_file, planner=planner) if path_file else None
    written = viz.show(world, path, output, host=host, port=port)
    if written is not None:
        typer.echo(f"wrote {written}")


@app.command(name="eval", add_help_option=False,
             context_settings={"allow_extra_args": True, "ignore_unknown_options": True})
def evaluate(ctx: typer.Context) -> None:
    """Run the paper's evaluation protocol; write tables, JSON, OMPL logs and figures
    (simpnet eval --help lists the options)."""
    from simpnet.eval.__main__ import main as eval_main

    raise typer.Exit(eval_main(list(ctx.args)))


@app.command()
def bench(planners: List[str] = typer.Option(["simpnet", "rrt-connect"], "--planner", help="Planners (repeat)."),
          families: List[str] = typer.Option(["simple", "complex"], "--family", help="Families (repeat)."),
          queries: int = typer.Option(20, help="Queries per workspace."),
          time_limit: float = typer.Option(5.0, help="Time limit per plan (s)."),
          out: Path = typer.Option(Path("bench_planners.json"), help="JSON output.")) -> None:
    """End-to-end planner benchmark on seeded unseen workspaces (JSON out)."""
    from simpnet.bench import run_bench

    report = run_bench(planners, families, queries=queries, time_limit=time_limit, out=out)
    typer.echo(f"wrote {out} (peak RSS {report['peak_rss_mib']:.0f} MiB)")


def main() -> None:
    app()


if __name__ == "__main__":
    main()
