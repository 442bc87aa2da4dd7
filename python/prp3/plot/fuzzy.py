"""Plots of fuzzy systems: the paper's Fig. 8 (membership functions) and Fig. 9 (output
surfaces, 3-D)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

import numpy as np

from . import axes_list, require_matplotlib

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..fuzzy import Fis

_UNITS = {
    "E": "E (quantised speed error, –)",
    "EC": "EC (quantised error rate, –)",
    "dKp": "ΔK_P (–)",
    "dKi": "ΔK_I (–)",
}


def membership_figure(fis: Fis, n: int = 601, axes: Any = None, title: str = "Fig. 8: membership functions") -> Figure:
    """Membership functions of every variable, one panel each (paper Fig. 8). Axes show
    each variable's universe in its own units (dimensionless for the paper's system); a
    Takagi–Sugeno system's outputs (functions, not sets) are left out."""
    plt = require_matplotlib()
    variables = fis.inputs + (fis.outputs if fis.kind == "mamdani" else ())
    if axes is None:
        fig, axes = plt.subplots(len(variables), 1, figsize=(6.4, 2.0 * len(variables)))
        axes = np.atleast_1d(axes)
    else:
        axes = axes_list("axes", axes, len(variables))
        fig = axes[0].figure
    for ax, v in zip(axes, variables, strict=False):
        x = np.linspace(v.range[0], v.range[1], n)
        mu = fis.membership(v.name, x)
        for s, m in zip(v.sets, mu, strict=True):
            ax.plot(x, m, label=s.name)
        if v.range[1] > v.range[0]:
            ax.set_xlim(*v.range)
        ax.set_ylim(0, 1.05)
        ax.set_xlabel(_UNITS.get(v.name, v.name))
        ax.set_ylabel("membership")
    if variables and variables[0].sets:
        axes[0].legend(ncol=min(7, len(variables[0].sets)), fontsize="small", loc="upper center")
    fig.suptitle(title)
    fig.tight_layout()
    return cast("Figure", fig)


def surface_figure(
    fis: Fis, n: int = 61, axes: Any = None, title: str = "Fig. 9: output surfaces of fuzzy reasoning"
) -> Figure:
    """Output surfaces of a two-input system over its input universes, one 3-D panel per
    output (paper Fig. 9), from exact inference on an n × n grid."""
    plt = require_matplotlib()
    a, b = fis.inputs[0], fis.inputs[1]
    x = np.linspace(a.range[0], a.range[1], n)
    y = np.linspace(b.range[0], b.range[1], n)
    xx, yy = np.meshgrid(x, y)
    z = fis.evaluate(np.column_stack([xx.ravel(), yy.ravel()]))
    outs = fis.outputs
    if axes is None:
        fig = plt.figure(figsize=(5.0 * len(outs), 4.4))
        axes = [fig.add_subplot(1, len(outs), k + 1, projection="3d") for k in range(len(outs))]
    else:
        axes = axes_list("axes", axes, len(outs))
        fig = axes[0].figure
    for k, (ax, v) in enumerate(zip(axes, outs, strict=False)):
        ax.plot_surface(xx, yy, z[:, k].reshape(n, n), cmap="viridis", linewidth=0)
        ax.set_xlabel(_UNITS.get(a.name, a.name))
        ax.set_ylabel(_UNITS.get(b.name, b.name))
        ax.set_zlabel(_UNITS.get(v.name, v.name))
        ax.set_title(v.name)
    fig.suptitle(title)
    return cast("Figure", fig)
