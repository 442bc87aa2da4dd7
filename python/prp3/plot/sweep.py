"""Plots of a sweep: each metric's distribution per controller, and the paired
differences of the contender against the baseline. (The paper tests one nominal case and
has no such figure; titles say "robustness sweep".)"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from . import axes_list, require_matplotlib

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..sweep.result import SweepResult


def _grid(n: int, axes: Any) -> tuple[Figure, list[Any]]:
    plt = require_matplotlib()
    if axes is None:
        cols = min(3, n)
        rows = -(-n // cols)
        # Constrained layout keeps the suptitle, titles and labels from overlapping.
        fig, grid = plt.subplots(
            rows, cols, figsize=(4.2 * cols, 3.2 * rows + 0.6), squeeze=False, layout="constrained"
        )
        flat = list(grid.reshape(-1))
        for extra in flat[n:]:
            extra.set_visible(False)
        return fig, flat[:n]
    flat = axes_list("ax", axes, n)
    return flat[0].figure, flat[:n]


def _label(name: str) -> str:
    """A metric name with its unit suffix turned into ``(unit)``."""
    for suffix, unit in (
        ("_mm_s2", "mm/s²"),
        ("_mm_s", "mm/s"),
        ("_deg", "deg"),
        ("_mm", "mm"),
        ("_s", "s"),
    ):
        if name.endswith(suffix):
            return f"{name[: -len(suffix)].replace('_', ' ')} ({unit})"
    return name.replace("_", " ")


def _few_ticks(ax: Any) -> None:
    """At most 5 x ticks and integer sample counts, so that long tick labels do not collide."""
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))


def _note_left_out(fig: Any, left_out: list[str], why: str) -> None:
    """Name, under the figure, the metrics that have no panel (rather than empty panels)."""
    if left_out:
        # supxlabel takes part in the constrained layout: it cannot overlap the panels' labels.
        fig.supxlabel(f"not shown ({why}): " + ", ".join(left_out), fontsize=8, color="0.35")


def distributions_figure(result: SweepResult, axes: Any = None, bins: int = 30) -> Figure:
    """Histogram of every metric that has a finite value, one colour per controller
    (failed runs left out); the metrics without one are named under the figure."""
    names = [n for n in result.metric_names if any(np.isfinite(result.metric(c, n)).any() for c in result.controllers)]
    fig, flat = _grid(max(1, len(names)), axes)
    _note_left_out(fig, [n for n in result.metric_names if n not in names], "no finite values")
    for ax, name in zip(flat, names):
        for ctl in result.controllers:
            x = result.metric(ctl, name)
            x = x[np.isfinite(x)]
            if x.size:
                ax.hist(x, bins=bins, alpha=0.5, label=f"{ctl} (n = {x.size})")
        ax.set_xlabel(_label(name))
        ax.set_ylabel("samples")
        _few_ticks(ax)
    if flat and names:
        flat[0].legend(fontsize=8)
    fig.suptitle(f"Robustness sweep: metric distributions ({len(result.samples)} samples, seed {result.seed})")
    return fig


def paired_figure(
    result: SweepResult,
    baseline: str | None = None,
    contender: str | None = None,
    axes: Any = None,
    bins: int = 30,
) -> Figure:
    """Histogram of the paired differences contender − baseline of every metric, with the
    median and the 5–95 % band marked."""
    summary = result.summary(baseline, contender)

    def diff(name: str) -> Any:
        d = result.metric(summary.contender, name) - result.metric(summary.baseline, name)
        return d[np.isfinite(d)]

    names = [n for n in result.metric_names if diff(n).size]
    fig, flat = _grid(max(1, len(names)), axes)
    _note_left_out(fig, [n for n in result.metric_names if n not in names], "no paired samples")
    for ax, name in zip(flat, names):
        d = diff(name)
        s = summary.paired[name]
        ax.set_xlabel(f"Δ {_label(name)}")
        ax.set_ylabel("samples")
        ax.hist(d, bins=bins, color="tab:purple", alpha=0.7)
        ax.axvline(s.median, color="k", lw=1.2, label="median")
        ax.axvspan(s.p5, s.p95, color="k", alpha=0.1, label="5–95 %")
        ax.axvline(0.0, color="tab:red", lw=0.8, ls="--")
        ax.set_title(f"win rate {s.win_rate:.0%} (n = {s.n})", fontsize=9)
        _few_ticks(ax)
    if flat and names:
        flat[0].legend(fontsize=8)
    fig.suptitle(f"Robustness sweep: {summary.contender} − {summary.baseline}, paired")
    return fig
