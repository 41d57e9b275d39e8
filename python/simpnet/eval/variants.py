"""The planner variants of the evaluation and its settings (SPEC.md section 6).

A variant is one planner setting the evaluation runs: every neural planner of the registry
(:data:`simpnet.planners.REGISTRY`), SIMPNet with the hybrid fallback, SIMPNet in anytime
mode (SPEC 5.7: restarts until the time limit), SIMPNet's paper mode with MPNet's replanning
budget (:data:`ROUNDS_VARIANT`: 11 rounds, not SPEC's 5), its paper mode with checked steps
(:data:`CHECKED_VARIANT`), and the anytime hybrid as ``simpnet.plan`` runs it
with the library's defaults (these two are not in the default set, which is the paper's
fixed-rounds mode: ``select_variants(anytime=True)`` or ``simpnet eval --anytime`` adds them), and
the paper's two classical baselines under the budget rule plus their fixed-budget "-1s" twins,
and reseeded copies of the classical planner the paths are compared with (:data:`COST_REFERENCE`,
:data:`REFERENCE_SEEDS` draws per query in all).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Sequence

from simpnet._validate import _collision_backend
from simpnet.eval.paper import PAPER_PLANNER
from simpnet.neural import (BACKENDS as SAMPLER_BACKENDS, MPNET_REPLAN_ROUNDS, SPEC_REPLAN_ATTEMPTS,
                            replan_resolutions_for)
from simpnet.planners import NEURAL_PLANNERS, REGISTRY

__all__ = ["ANYTIME_HYBRID_VARIANT", "ANYTIME_VARIANT", "ANYTIME_VARIANTS", "COST_REFERENCE", "DEFAULT_VARIANTS",
           "MPNET_REPLAN_ROUNDS", "QUICK_QUERIES", "QUICK_VARIANTS", "REFERENCE_SEEDS", "ROUNDS_VARIANT", "VARIANTS",
           "EvalConfig", "Variant", "reseeded", "select_variants", "tabled"]


@dataclass(frozen=True)
class Variant:
    """One planner setting of the evaluation.

    ``budget``: "neural" (``EvalConfig.neural_time_limit``), "simpnet-mean" (the paper's rule:
    SIMPNet's mean planning time in the environment) or "fixed" (``EvalConfig.fixed_budget``).
    ``options`` are extra keyword options of ``simpnet.plan``. ``verify``: the planner holds
    its paths to the evaluator's re-check itself (``verify_resolution`` =
    ``EvalConfig.validate_resolution``): the two variants beyond the paper (hybrid, anytime),
    whose point is to return a valid path; the paper's fixed-rounds variants plan as the paper
    did, and the re-check counts what they return.
    """

    id: str
    label: str
    planner: str
    budget: str
    options: tuple[tuple[str, Any], ...] = ()
    verify: bool = False
    #: A reseeded copy: the id of the variant it repeats with another seed (its own id; seeds
    #: derive from the id), pooled with it where a query's cost needs more than one draw
    #: (:data:`REFERENCE_SEEDS`); None for every other variant.
    seed_of: str | None = None

    @property
    def neural(self) -> bool:
        return self.budget == "neural"


#: The planner whose mean time sets the budget rule, and the classical planners it budgets.
BUDGET_PLANNER = PAPER_PLANNER
PAPER_CLASSICAL = ("rrt-connect", "informed-rrt-star")
FIXED_SUFFIX = "-1s"
#: SIMPNet restarting until its time limit (SPEC 5.7) instead of stopping after the paper's rounds.
ANYTIME_VARIANT = f"{BUDGET_PLANNER}-anytime"
#: The anytime hybrid with the library's defaults (README, "Python"): DEFAULT_PROPOSALS per network
#: call, the obstacle encoder without dropout (DEFAULT_ENCODER_DROPOUT), DEFAULT_CORNER_CUTS corner-cutting halvings, DEFAULT_SHORTCUT_ROUNDS round(s) of shortcutting, restarts of the network alone for the first ANYTIME_HYBRID_WAIT seconds, then RRTConnect
#: joining what the network cannot. What a user of ``simpnet.plan(..., anytime=True,
#: fallback=True, fallback_after=0.05)`` gets; the wait was chosen on the seen workspaces
#: (bench/bench_anytime.py --seen).
ANYTIME_HYBRID_VARIANT = f"{BUDGET_PLANNER}-anytime-hybrid"
ANYTIME_HYBRID_WAIT = 0.05
#: The variants ``anytime=True`` adds.
ANYTIME_VARIANTS = (ANYTIME_VARIANT, ANYTIME_HYBRID_VARIANT)
#: SIMPNet's paper mode (one proposal, the paper's sampler, contraction alone, fixed rounds) with
#: MPNet's replanning budget: how much of Table III's drop with the obstacle count is the round
#: budget rather than the network. Rounds past SPEC's five use its last resolution.
ROUNDS_VARIANT = f"{BUDGET_PLANNER}-{MPNET_REPLAN_ROUNDS}-rounds"
#: SIMPNet's paper mode with checked steps (``checked_steps``): each proposal whose segment from its
#: chain's head collides is dropped, where the paper's lazy search keeps it and leaves the crossing
#: to the replanning rounds. SPEC's 5 rounds: how much of Table III's drop is the lazy search.
CHECKED_VARIANT = f"{BUDGET_PLANNER}-checked-steps"
#: The variants of SIMPNet's own planner that run wherever its paper mode does.
SIMPNET_MODES = (ROUNDS_VARIANT, CHECKED_VARIANT, *ANYTIME_VARIANTS)
#: The classical planner the neural planners' paths are compared with query by query (docs/results.md).
COST_REFERENCE = "rrt-connect" + FIXED_SUFFIX
#: Its draws per query: COST_REFERENCE and its reseeded copies (``<id>-seed2`` ...). One RRTConnect
#: plan's cost varies by 19 % per query (the median coefficient of variation of the five draws on
#: the paper's hard complex-unseen queries, eccc85c): against one draw alone the median per-query
#: cost ratio of the same hybrid paths ranged from 0.776 to 0.817 over the five.
REFERENCE_SEEDS = 5


def _variants() -> dict[str, Variant]:
    label = {name: REGISTRY[name].label for name in (*NEURAL_PLANNERS, *PAPER_CLASSICAL)}
    budget = BUDGET_PLANNER
    # The paper's planner draws one proposal per network call from the paper's sampler (dropout in
    # its obstacle encoder too), shortens its paths by the lazy contraction alone and replans up to
    # SPEC's 5 rounds (the library's defaults: 4 proposals, the encoder without dropout, corner
    # cutting, shortcutting, MPNet's 11 rounds).
    one = (("proposals", 1), ("corner_cuts", 0), ("shortcut_rounds", 0), ("encoder_dropout", True),
           ("replan_attempts", SPEC_REPLAN_ATTEMPTS))
    rounds = tuple((k, MPNET_REPLAN_ROUNDS if k == "replan_attempts" else v) for k, v in one)
    variants = [Variant(name, label[name], name, "neural", one) for name in NEURAL_PLANNERS]
    variants.append(Variant(f"{budget}-hybrid", f"{label[budget]} hybrid", budget, "neural",
                            (("fallback", True),) + one, verify=True))
    variants.append(Variant(ROUNDS_VARIANT, f"{label[budget]} ({MPNET_REPLAN_ROUNDS} rounds)", budget, "neural",
                            rounds))
    variants.append(Variant(CHECKED_VARIANT, f"{label[budget]} (checked steps)", budget, "neural",
                            one + (("checked_steps", True),)))
    variants.append(Variant(ANYTIME_VARIANT, f"{label[budget]} anytime", budget, "neural",
                            (("anytime", True),) + one, verify=True))
    variants.append(Variant(ANYTIME_HYBRID_VARIANT, f"{label[budget]} anytime hybrid (library defaults)", budget,
                            "neural", (("anytime", True), ("fallback", True), ("fallback_after", ANYTIME_HYBRID_WAIT)),
                            verify=True))
    variants += [Variant(name, label[name], name, "simpnet-mean") for name in PAPER_CLASSICAL]
    variants += [Variant(name + FIXED_SUFFIX, f"{label[name]} (fixed)", name, "fixed")
                 for name in PAPER_CLASSICAL]
    reference = next(v for v in variants if v.id == COST_REFERENCE)
    variants += [Variant(f"{reference.id}-seed{k}", f"{reference.label}, seed {k}", reference.planner, reference.budget,
                         reference.options, reference.verify, seed_of=reference.id)
                 for k in range(2, REFERENCE_SEEDS + 1)]
    return {v.id: v for v in variants}


VARIANTS: dict[str, Variant] = _variants()
"""Every variant id ``run_eval(planners=...)`` accepts, in table order."""

DEFAULT_VARIANTS = tuple(v for v in VARIANTS if v not in ANYTIME_VARIANTS)
#: ``quick=True`` runs these unless ``planners`` says otherwise.
QUICK_VARIANTS = (BUDGET_PLANNER, *PAPER_CLASSICAL)
#: Queries per environment in quick mode.
QUICK_QUERIES = 5


def runs_here(variant: str, planners: Sequence[str] | None) -> bool:
    """Whether ``variant`` runs in an environment whose suite lists ``planners`` (None: every
    variant). The anytime variants, the 11-round one and the checked-steps one run wherever
    SIMPNet's paper mode does: they are that planner using its time limit, MPNet's rounds or
    checked steps (so Table III reports them); a
    reseeded copy wherever the variant it repeats does."""
    if planners is None or variant in planners:
        return True
    repeats = VARIANTS[variant].seed_of if variant in VARIANTS else None
    if repeats is not None:
        return runs_here(repeats, planners)
    return variant in SIMPNET_MODES and BUDGET_PLANNER in planners


def tabled(variants: Sequence[str]) -> list[str]:
    """The ids of ``variants`` the tables and figures show: the known ones but the reseeded copies
    (pooled into the variant they repeat where their draws count: ``metrics.pool_draws``)."""
    return [v for v in variants if v in VARIANTS and not VARIANTS[v].seed_of]


def reseeded(variant: str) -> list[str]:
    """``variant`` and its reseeded copies (:attr:`Variant.seed_of`), in table order."""
    return [v.id for v in VARIANTS.values() if variant in (v.id, v.seed_of)]


def select_variants(planners: Sequence[str] | None, quick: bool, anytime: bool = False) -> list[str]:
    """The variant ids to run, in table order, without duplicates (``anytime``: plus
    :data:`ANYTIME_VARIANTS`); ValueError naming ``planners`` for an unknown id or none at all."""
    chosen = list(QUICK_VARIANTS if quick else DEFAULT_VARIANTS) if planners is None else list(planners)
    if anytime:
        chosen += ANYTIME_VARIANTS
    unknown = [p for p in chosen if p not in VARIANTS]
    if unknown or not chosen:
        raise ValueError(f"planners: expected some of {', '.join(VARIANTS)}, got {chosen!r}")
    return [v for v in VARIANTS if v in chosen]


@dataclass(frozen=True)
class EvalConfig:
    """Settings of one evaluation; runs made with other settings are not reused on resume.

    ``plan_resolution``: motion-check step (rad) every planner plans with (classical
    ``resolution``, neural ``resolution``; the neural replanning resolutions are SPEC's
    (0.04, 0.04, 0.03, 0.02, 0.02) scaled by plan_resolution / 0.05). ``validate_resolution``:
    the step at which every returned path is re-checked by the evaluator before it counts as a
    success. ``neural_time_limit``: wall-clock cap (s) of a neural plan. ``fixed_budget``: the
    "-1s" classical variants' time limit (s). ``min_budget``: floor (s) of the budget rule's
    time limit. ``seed``: base of every plan's seed. ``chunk_size``: queries per job.
    ``checker``: the collision backend every planner plans on and the evaluator re-checks with
    ("spheres" or "fcl", the same verdicts; or "cover", conservative: README "Collision backends"). ``sampler``: the
    neural planners' sampler backend: "native" (the core's engine on the model's ``.simpnet``
    file), "torchscript" (the TorchScript file called back in Python; any user network) or
    "auto" (``simpnet.plan``'s rule: native where the ``.simpnet`` file exists). The same
    networks; dropout is drawn from different streams. Each run records the backend it used.
    """

    plan_resolution: float = 0.01
    validate_resolution: float = 0.002
    neural_time_limit: float = 5.0
    fixed_budget: float = 1.0
    min_budget: float = 0.001
    seed: int = 0
    chunk_size: int = 5
    checker: str = "spheres"
    sampler: str = "auto"

    def __post_init__(self) -> None:
        _collision_backend(self.checker, "checker")
        if self.sampler not in ("auto", *SAMPLER_BACKENDS):
            raise ValueError(f"sampler: expected 'auto' or one of {SAMPLER_BACKENDS}, got {self.sampler!r}")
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

    def time_limit(self, variant: Variant) -> float:
        """The time limit of a variant not under the budget rule."""
        return self.neural_time_limit if variant.neural else self.fixed_budget

    def fingerprint(self) -> dict[str, Any]:
        """The settings a stored run must share to be reused (chunk_size is scheduling only)."""
        d = asdict(self)
        d.pop("chunk_size")
        return d
