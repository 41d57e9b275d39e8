"""Figures of an evaluation (matplotlib ``Figure`` + Agg canvas; no pyplot global state).

They read the run records and the summary only, so they can be redrawn from ``runs.jsonl``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from simpnet.eval.metrics import in_all

__all__ = ["plot_cost_distributions", "plot_success_vs_obstacles", "plot_time_vs_success"]


def _figure(width: float, height: float) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415
    from matplotlib.figure import Figure  # noqa: PLC0415

    fig = Figure(figsize=(width, height), dpi=110)
    FigureCanvasAgg(fig)
    return fig


def _grid(n: int) -> tuple[int, int]:
    cols = min(n, 4)
    return (n + cols - 1) // cols, cols


def _save(fig: Any, path: str | os.PathLike) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path)
    return path


def plot_time_vs_success(records: Sequence[dict[str, Any]], environments: Sequence[str],
                         variants: Sequence[str], labels: dict[str, str], path: str | os.PathLike,
                         subset: str = "all") -> Path:
    """Per environment: the fraction of queries solved within time t, per variant (log t)."""
    rows, cols = _grid(len(environments))
    fig = _figure(4.2 * cols, 3.4 * rows)
    for k, env in enumerate(environments):
        ax = fig.add_subplot(rows, cols, k + 1)
        for v in variants:
            rs = [r for r in records if r["environment"] == env and r["variant"] == v
                  and (r["hard"] if subset == "hard" else in_all(r))]
            if not rs:
                continue
            t = np.sort([max(float(r["planning_time"]), 1e-5) for r in rs if r["solved"]])
            if len(t) == 0:
                ax.plot([], [], label=f"{labels.get(v, v)} (0 %)")
                continue
            frac = np.arange(1, len(t) + 1) / len(rs) * 100
            ax.step(np.concatenate([[t[0]], t]), np.concatenate([[0], frac]), where="post",
                    label=labels.get(v, v))
        ax.set_xscale("log")
        from matplotlib.ticker import NullFormatter  # noqa: PLC0415

        ax.xaxis.set_minor_formatter(NullFormatter())  # minor labels overlap on short ranges
        ax.set_ylim(0, 101)
        ax.set_xlabel("planning time (s)")
        ax.set_ylabel("solved (%)")
        ax.set_title(env + ("" if subset == "all" else " (hard)"), fontsize=10)
        ax.grid(True, alpha=0.3)
        if k == 0 and ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    return _save(fig, path)


def plot_cost_distributions(records: Sequence[dict[str, Any]], environments: Sequence[str],
                            variants: Sequence[str], labels: dict[str, str],
                            path: str | os.PathLike) -> Path:
    """Per environment: box plots of the cost of the solved paths of the uniform sample ("all"),
    per variant."""
    rows, cols = _grid(len(environments))
    fig = _figure(4.2 * cols, 3.6 * rows)
    for k, env in enumerate(environments):
        ax = fig.add_subplot(rows, cols, k + 1)
        data, names = [], []
        for v in variants:
            costs = [float(r["cost"]) for r in records
                     if r["environment"] == env and r["variant"] == v and r["solved"] and in_all(r)]
            if costs:
                data.append(costs)
                names.append(labels.get(v, v))
        if data:
            ax.boxplot(data, showfliers=True)
            ax.set_xticks(range(1, len(names) + 1), names, rotation=45, ha="right", fontsize=7)
        ax.set_ylabel("cost (rad)")
        ax.set_title(env, fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
    return _save(fig, path)


def plot_success_vs_obstacles(points: dict[str, list[tuple[int, float]]], path: str | os.PathLike,
                              paper: dict[int, float] | None = None) -> Path:
    """Success rate (%) against the obstacle count; ``points`` maps a series name to (n, S)."""
    fig = _figure(4.8, 3.6)
    ax = fig.add_subplot(1, 1, 1)
    for name, pts in points.items():
        if pts:
            x, y = zip(*sorted(pts))
            ax.plot(x, y, marker="o", label=name)
    if paper:
        x, y = zip(*sorted(paper.items()))
        ax.plot(x, y, marker="s", linestyle="--", color="gray", label="paper")
    ax.set_xlabel("obstacles seen by the network")
    ax.set_ylabel("solved (%)")
    ax.set_ylim(0, 101)
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    return _save(fig, path)
