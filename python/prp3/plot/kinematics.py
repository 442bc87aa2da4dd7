"""Plots of the kinematics: the paper's Fig. 6 (joint curves of the gate path) and a
workspace slice (reachable region coloured by the Jacobian's condition number)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

import numpy as np

from .._arrays import number
from . import axes_list, require_matplotlib

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..kinematics import JointTrajectory, WorkspaceSlice


def joint_figure(jt: JointTrajectory, axes: Any = None, motor: bool = False) -> Figure:
    """Joint displacement, velocity and acceleration of the three legs against time (the
    paper's Fig. 6 shows the displacements), in one unit system: mm, mm/s, mm/s² (or deg,
    deg/s, deg/s² of motor with ``motor=True``, through ``jt.transmission_deg_per_mm``).
    Joints that coincide (1 and 2 on the paper's path) are drawn apart (dashed, markers)
    and a note says so."""
    plt = require_matplotlib()
    fig: Figure
    if axes is None:
        fig, axes = plt.subplots(3, 1, sharex=True, figsize=(6.4, 7.0), layout="constrained")
    else:
        axes = axes_list("axes", axes, 3)
        fig = axes[0].figure
    k = jt.transmission_deg_per_mm if motor else 1.0
    unit = "deg" if motor else "mm"
    series = [
        (k * jt.q, f"displacement ({unit})"),
        (k * jt.q_dot, f"velocity ({unit}/s)"),
        (k * jt.q_ddot, f"acceleration ({unit}/s²)"),
    ]
    styles = [
        {"ls": "-", "lw": 2.6, "alpha": 0.55},
        {"ls": "--", "lw": 1.3, "marker": "o", "ms": 3.5, "markevery": max(1, len(jt.t) // 24)},
        {"ls": "-", "lw": 1.4},
    ]
    for ax, (data, label) in zip(axes, series):
        for leg in range(3):
            ax.plot(jt.t, data[:, leg], label=f"joint {leg + 1}", color=f"C{leg}", **styles[leg])
        ax.set_ylabel(label)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    gap = float(np.max(np.abs(jt.q[:, 0] - jt.q[:, 1]))) if len(jt.t) else np.inf
    same = gap <= 1e-6 * max(1.0, float(np.max(np.abs(jt.q))))
    # The note rides in the legend's title: it then never covers a curve.
    note = f"joints 1 and 2 coincide (max |q1 − q2| = {gap:.1e} mm)" if same else None
    axes[0].legend(
        ncols=3,
        fontsize="small",
        loc="lower center",
        bbox_to_anchor=(0.5, 1.0),
        frameon=False,
        title=note,
        title_fontsize="small",
    )
    title = "Fig. 6 — curves of the joints of the 3-PRP robot"
    if motor:
        title += f" (motor, {jt.transmission_deg_per_mm:g} deg/mm)"
    fig.suptitle(title)
    return cast("Figure", fig)  # mypy reads the assignment from an Axes as Any


def workspace_figure(ws: WorkspaceSlice, ax: Any = None, max_condition: float = 20.0) -> Figure:
    """The reachable part of a workspace slice coloured by the Jacobian's condition number
    (clipped at ``max_condition``); unreachable points are left blank."""
    plt = require_matplotlib()
    fig: Figure
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 5.2))
    else:
        ax = axes_list("ax", ax, 1)[0]
        fig = ax.figure
    max_condition = number("max_condition", max_condition)
    cond = np.where(ws.reachable, np.minimum(ws.condition, max_condition), np.nan)
    mesh = ax.pcolormesh(ws.u, ws.v, cond, shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=f"condition number of J (clipped at {max_condition:g})")
    if np.any(ws.reachable) and not np.all(ws.reachable):
        ax.contour(ws.u, ws.v, ws.reachable.astype(float), levels=[0.5], colors="k", linewidths=0.8)
    ax.set_xlabel(ws.axes[0])
    ax.set_ylabel(ws.axes[1])
    name, _, unit = ws.fixed[0].partition(" (")
    ax.set_title(f"Workspace slice at {name} = {ws.fixed[1]:g} {unit.rstrip(')')}".rstrip())
    ax.set_aspect("equal" if "deg" not in "".join(ws.axes) else "auto")
    return cast("Figure", fig)
