"""Plots of the planner: the paper's Figs. 3, 4 and 5."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from . import axes_list, require_matplotlib

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..planner import GatePath, PointToPoint, Trajectory


def _fig_ax(ax: Any, **kw: Any) -> tuple[Figure, Any]:
    plt = require_matplotlib()
    if ax is None:
        fig, ax = plt.subplots(**kw)
        return fig, ax
    ax = axes_list("ax", ax, 1)[0]
    figure: Figure = ax.figure
    return figure, ax


def profile_figure(motion: PointToPoint, n: int = 501, axes: Any = None) -> Figure:
    """Displacement, velocity and acceleration of one motion (the paper's Fig. 3 shows
    the traverse S2). Units: mm, m/s, m/s²."""
    plt = require_matplotlib()
    if axes is None:
        _, axes = plt.subplots(3, 1, sharex=True, figsize=(6.4, 6.4))
    axes = axes_list("axes", axes, 3)
    fig: Figure = axes[0].figure
    t = np.linspace(0.0, motion.duration, n)
    s = motion.sample(t)
    axes[0].plot(t, s.position)
    axes[0].set_ylabel("displacement (mm)")
    axes[1].plot(t, s.velocity / 1000.0)
    axes[1].set_ylabel("velocity (m/s)")
    axes[2].plot(t, s.acceleration / 1000.0)
    axes[2].set_ylabel("acceleration (m/s²)")
    axes[2].set_xlabel("time (s)")
    for a in axes:
        a.grid(True, alpha=0.3)
    axes[0].set_title(
        f"Fig. 3 — {type(motion).__name__} over {abs(motion.distance):g} mm in "
        f"{motion.duration:g} s (peak {motion.peak_velocity / 1000:.3g} m/s, "
        f"{motion.peak_acceleration / 1000:.3g} m/s²)"
    )
    fig.tight_layout()
    return fig


def axes_figure(traj: Trajectory, ax: Any = None) -> Figure:
    """x, y, z of the platform against time (the paper's Fig. 4), mm."""
    fig, ax = _fig_ax(ax)
    for k, name in enumerate("xyz"):
        ax.plot(traj.t, traj.position[:, k], label=name)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("position (mm)")
    ax.set_title("Fig. 4 — displacements of the x, y, z axes")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def path_figure(traj: Trajectory, ax: Any = None) -> Figure:
    """The platform's path in the x–z plane (the paper's Fig. 5), mm."""
    fig, ax = _fig_ax(ax)
    ax.plot(traj.position[:, 0], traj.position[:, 2])
    ax.plot(traj.position[[0, -1], 0], traj.position[[0, -1], 2], "o")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("z (mm)")
    ax.set_title("Fig. 5 — path of the moving platform")
    ax.grid(True, alpha=0.3)
    return fig


def gate_figures(path: GatePath, n: int = 1201) -> dict[str, Figure]:
    """Figs. 3, 4, 5 of a gate path, keyed ``fig3``, ``fig4``, ``fig5``."""
    traj = path.sample(n=n)
    return {
        "fig3": profile_figure(path.segments[1]),
        "fig4": axes_figure(traj),
        "fig5": path_figure(traj),
    }
