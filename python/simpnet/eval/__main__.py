"""``python -m simpnet.eval``: the evaluation from the command line (``simpnet eval`` mirrors it).

    python -m simpnet.eval --suite paper [--quick] [--planner simpnet --planner rrt-connect ...]
    python -m simpnet.eval --make-suites suites
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from simpnet.eval.runner import VARIANTS, EvalConfig, run_eval


def main(argv: list[str] | None = None) -> int:
    defaults = EvalConfig()
    p = argparse.ArgumentParser(prog="simpnet eval", description=__doc__.splitlines()[0])
    p.add_argument("--suite", default="paper", help="paper | obstacles | extended | a suite .json")
    p.add_argument("--quick", action="store_true", help="5 queries per environment, few planners")
    p.add_argument("--planner", action="append", choices=list(VARIANTS), help="variant (repeat); default all")
    p.add_argument("--out", type=Path, default=Path("results"), help="results root")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--models", type=Path, default=None, help="folder of <planner>-<family>.pt models")
    p.add_argument("--no-resume", action="store_true", help="start the runs file afresh")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--plan-resolution", type=float, default=defaults.plan_resolution)
    p.add_argument("--validate-resolution", type=float, default=defaults.validate_resolution)
    p.add_argument("--neural-time-limit", type=float, default=defaults.neural_time_limit)
    p.add_argument("--fixed-budget", type=float, default=defaults.fixed_budget)
    p.add_argument("--seed", type=int, default=defaults.seed)
    p.add_argument("--doc", type=Path, default=None, help="also write the results document here")
    p.add_argument("--make-suites", type=Path, default=None, metavar="DIR",
                   help="write the suite files to DIR and exit")
    args = p.parse_args(argv)
    if args.make_suites is not None:
        from simpnet.eval.suites import make_suites  # noqa: PLC0415

        for path in make_suites(args.make_suites):
            print(path)
        return 0
    config = EvalConfig(plan_resolution=args.plan_resolution, validate_resolution=args.validate_resolution,
                        neural_time_limit=args.neural_time_limit, fixed_budget=args.fixed_budget,
                        seed=args.seed)
    run_dir = run_eval(args.suite, quick=args.quick, planners=args.planner, out_dir=args.out,
                       workers=args.workers, models_dir=args.models, resume=not args.no_resume,
                       progress=not args.no_progress, config=config)
    if args.doc is not None:
        from simpnet.eval.report import write_results_doc  # noqa: PLC0415

        command = "simpnet eval " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
        write_results_doc([run_dir], args.doc, command=command)
    print((run_dir / "tables.md").read_text(encoding="utf-8"))
    print(f"results: {run_dir}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
