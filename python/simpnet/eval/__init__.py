"""Evaluation of the planners on fixed problem suites: the paper's Tables I-III (SPEC.md section 6).

* :func:`make_suites` writes the problem suites (``suites/*.json``), deterministically;
* :func:`run_eval` plans every query of a suite with every planner variant (in parallel,
  seeded, resumable) and writes the run folder: every run (``runs.jsonl``), the tables
  (Markdown, CSV), ``results.json``, OMPL benchmark logs and figures;
* :func:`write_report` rewrites a run folder's outputs from its runs, and
  :func:`write_results_doc` writes ``docs/results.md`` from run folders.

Modules: ``suites`` (problems), ``variants`` (planner settings, :class:`EvalConfig`),
``runner`` (scheduling), ``jobs`` (planning one job), ``records`` (the run folder's files),
``metrics``, ``paper`` (the paper's
figures), ``report`` (tables, results document), ``ompl_log``, ``figures``.
"""

from simpnet.eval.records import current_runs, load_runs
from simpnet.eval.report import load_report, write_report, write_results_doc
from simpnet.eval.runner import run_eval
from simpnet.eval.variants import CHECKED_VARIANT, DEFAULT_VARIANTS, QUICK_VARIANTS, ROUNDS_VARIANT, VARIANTS, EvalConfig, Variant
from simpnet.eval.suites import SUITE_NAMES, Environment, Suite, build_suite, load_suite, make_suites

__all__ = [
    "DEFAULT_VARIANTS",
    "QUICK_VARIANTS",
    "ROUNDS_VARIANT",
    "CHECKED_VARIANT",
    "SUITE_NAMES",
    "VARIANTS",
    "Environment",
    "EvalConfig",
    "Suite",
    "Variant",
    "build_suite",
    "current_runs",
    "load_report",
    "load_runs",
    "load_suite",
    "make_suites",
    "run_eval",
    "write_report",
    "write_results_doc",
]
