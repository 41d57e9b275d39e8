"""The paper's published figures (SPEC.md section 6), for the tables to print beside ours.

Measured by the authors in Python with ROS/MoveIt on an i7-1355U laptop; T in seconds (mean),
C the mean joint-space cost of successful paths, S the success rate in percent. The paper
gives no std, median or hard-subset figures.
"""

from __future__ import annotations

from typing import Mapping, NamedTuple

__all__ = ["PAPER_ENVIRONMENTS", "PAPER_PLANNER", "PAPER_TABLE1", "PAPER_TABLE2_PAIR", "PAPER_TABLE2_S", "PAPER_TABLE3_S", "PaperFigure",
           "paper_figure"]

#: The paper's planner (our variant id): Table III and the time ratio are about it.
PAPER_PLANNER = "simpnet"
#: Table II compares these two variants.
PAPER_TABLE2_PAIR = (PAPER_PLANNER, "simpnet-relaxedfk")

#: Table I/II environments in the paper's column order.
PAPER_ENVIRONMENTS = ("simple-seen", "simple-unseen", "complex-seen", "complex-unseen")


class PaperFigure(NamedTuple):
    T: float | None
    C: float | None
    S: float | None


def _rows(values: tuple[tuple[float, float, float], ...]) -> dict[str, PaperFigure]:
    return {env: PaperFigure(*v) for env, v in zip(PAPER_ENVIRONMENTS, values)}


#: Table I: planner (our variant id) -> environment -> (T, C, S).
PAPER_TABLE1: Mapping[str, Mapping[str, PaperFigure]] = {
    "simpnet": _rows(((0.82, 5.79, 95), (0.67, 5.9, 97), (7.4, 6.3, 72), (6.3, 5.9, 65))),
    "rrt-connect": _rows(((1.1, 10, 97), (1.22, 10.1, 97), (3.2, 8.6, 75), (4.9, 9.9, 68))),
    "informed-rrt-star": _rows(((1.2, 5.2, 77), (1.3, 5.3, 84), (7.5, 4.7, 45), (6.4, 4.0, 34))),
    "mpnet": _rows(((0.95, 5.9, 94), (0.94, 5.7, 92), (7.1, 4.8, 47), (20.1, 4.4, 37))),
    "kg-planner": _rows(((0.80, 5.8, 93), (0.91, 5.8, 97), (4.0, 5.7, 60), (6.8, 5.7, 38))),
}

#: Table II: RelaxedFK-SIMPNet's success rate (%) per environment (SIMPNet's is in Table I).
PAPER_TABLE2_S: Mapping[str, float] = dict(zip(PAPER_ENVIRONMENTS, (96, 98, 63, 54)))

#: Table III: the complex-trained SIMPNet's success rate (%) by obstacle count.
PAPER_TABLE3_S: Mapping[int, float] = {4: 90, 5: 70, 6: 62, 7: 55}


def paper_figure(variant: str, environment: str) -> PaperFigure | None:
    """The paper's (T, C, S) for our ``variant`` id in ``environment``, or None.

    The classical planners' figures belong to the budget-rule variants ("rrt-connect",
    "informed-rrt-star"), the paper's protocol; RelaxedFK has S only (Table II).
    """
    if variant == "simpnet-relaxedfk":
        s = PAPER_TABLE2_S.get(environment)
        return None if s is None else PaperFigure(None, None, s)
    return PAPER_TABLE1.get(variant, {}).get(environment)
