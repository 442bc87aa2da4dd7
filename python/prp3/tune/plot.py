"""Figures of ``prp3.tune``: Bode plots of the loops with margins marked, and the
convergence of an optimisation. matplotlib is imported only here, on first use."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, cast

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .margins import LoopMargins, Margins


def _pyplot() -> Any:
    from ..plot import require_matplotlib

    return require_matplotlib()


def _mark(ax_mag: Any, ax_ph: Any, m: LoopMargins) -> None:
    """Draw the gain crossover (phase margin) and phase crossover (gain margin)."""
    if math.isfinite(m.crossover_rad_s):
        wc = m.crossover_rad_s
        ax_mag.axvline(wc, color="C1", lw=0.8, ls="--")
        ax_ph.axvline(wc, color="C1", lw=0.8, ls="--")
        ax_ph.plot([wc, wc], [-180.0, -180.0 + m.phase_margin_deg], color="C1", lw=2.5)
        ax_ph.annotate(f"PM {m.phase_margin_deg:.3g}° at {wc:.3g} rad/s", (wc, -180.0), fontsize=8, color="C1")
    if math.isfinite(m.phase_crossover_rad_s):
        wp = m.phase_crossover_rad_s
        db = -20.0 * math.log10(m.gain_margin)
        ax_mag.plot([wp, wp], [db, 0.0], color="C3", lw=2.5)
        ax_mag.annotate(f"GM {m.gain_margin:.3g} at {wp:.3g} rad/s", (wp, db), fontsize=8, color="C3")


def bode_figure(result: Margins, n: int = 2000) -> Figure:
    """Magnitude and phase of L_s and L_p side by side, margins marked."""
    plt = _pyplot()
    lo, hi = result.frequency_range_rad_s
    w = np.logspace(math.log10(lo), math.log10(hi), int(n))
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), sharex="col")
    loops = [("speed loop L_s", result.loops.speed_open, result.speed)]
    loops.append(("position loop L_p (speed loop closed)", result.loops.position_open, result.position))
    for col, (title, fn, m) in enumerate(loops):
        values = fn(w)
        ax_mag, ax_ph = axes[0, col], axes[1, col]
        ax_mag.semilogx(w, 20.0 * np.log10(np.abs(values)))
        ax_ph.semilogx(w, np.degrees(np.unwrap(np.angle(values))))
        ax_mag.axhline(0.0, color="k", lw=0.5)
        ax_ph.axhline(-180.0, color="k", lw=0.5)
        _mark(ax_mag, ax_ph, m)
        ax_mag.set_title(title + (" — fuzzy PI at rest" if result.linearised and col == 0 else ""))
        ax_mag.set_ylabel("|L| (dB)")
        ax_ph.set_ylabel("∠L (deg)")
        ax_ph.set_xlabel("ω (rad/s)")
    fig.tight_layout()
    return cast("Figure", fig)


def convergence_figure(costs: Any, feasible: Any, title: str = "") -> Figure:
    """Each evaluation's cost and the best so far, against the evaluation count."""
    plt = _pyplot()
    c = np.asarray(costs, dtype=float)
    ok = np.asarray(feasible, dtype=bool)
    fig, ax = plt.subplots(figsize=(7, 4))
    k = np.arange(1, c.size + 1)
    ax.semilogy(k[ok], c[ok], ".", ms=3, alpha=0.4, label="feasible evaluations")
    best = np.minimum.accumulate(np.where(ok, c, np.inf))
    ax.semilogy(k, best, "-", color="C3", label="best so far")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("cost")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    return cast("Figure", fig)


def tracking_figure(before: Any, after: Any, leg: int, costs: tuple[float, float]) -> Figure:
    """Leg ``leg``'s tracking error (deg) before and after tuning; a diverging run is left out."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4))
    for label, cascade, cost in (("before", before, costs[0]), ("after", after, costs[1])):
        try:
            r = cascade.simulate_leg(leg)
        except ArithmeticError:
            continue
        ax.plot(r.t, r.error, label=f"{label}: cost {cost:.4g}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"joint {leg} tracking error (deg)")
    ax.legend()
    fig.tight_layout()
    return cast("Figure", fig)
