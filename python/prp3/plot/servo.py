"""Plots of the servo simulation: the paper's Figs. 12–14."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from . import require_matplotlib

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..servo import ServoResponse

_FIG = {3: "Fig. 12", 1: "Fig. 13"}


def _fig_ax(ax: Any) -> tuple[Figure, Any]:
    plt = require_matplotlib()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        return fig, ax
    figure: Figure = ax.figure
    return figure, ax


def response_figure(resp: ServoResponse, kind: str = "tracking", ax: Any = None) -> Figure:
    """One response: ``kind`` "tracking", "error", "speed" or "gains"."""
    fig, ax = _fig_ax(ax)
    label = str(resp.meta.get("controller", ""))
    if kind == "tracking":
        ax.plot(resp.t, resp.reference, label="reference")
        ax.plot(resp.t, resp.output, label=label or "output")
        ax.set_ylabel("joint angle (deg)")
        ax.set_title("Joint tracking (paper Figs. 12–13)")
    elif kind == "error":
        ax.plot(resp.t, resp.error, label=label)
        ax.set_ylabel("tracking error θ − r (deg)")
        ax.set_title("Tracking error (paper Fig. 14)")
    elif kind == "speed":
        ax.plot(resp.t, resp.speed_reference, label="speed reference")
        ax.plot(resp.t, resp.speed, label="speed")
        ax.set_ylabel("speed (deg/s)")
        ax.set_title("Speed loop")
    elif kind == "gains":
        ax.plot(resp.t, resp.kp, label="K_P")
        ax.plot(resp.t, resp.ki, label="K_I")
        ax.set_ylabel("gain")
        ax.set_title("Speed PI gains K_P(t), K_I(t)")
    else:
        raise ValueError(f"invalid kind = {kind!r}: allowed 'tracking', 'error', 'speed' or 'gains'")
    ax.set_xlabel("t (s)")
    ax.legend()
    return fig


#: Line styles of successive curves (solid, dashed, dotted).
_STYLES = ("-", "--", ":")


def tracking_figure(responses: Mapping[str, ServoResponse], leg: int = 3, ax: Any = None) -> Figure:
    """Reference and outputs of several controllers for one joint: the paper's Fig. 12
    (leg 3) or Fig. 13 (leg 1). ``responses`` maps a label to a response."""
    fig, ax = _fig_ax(ax)
    first = next(iter(responses.values()))
    ax.plot(first.t, first.reference, "k--", label="reference")
    # Later curves dashed and thinner: curves that coincide (the fuzzy PI under the preset's
    # reading tracks like the PI) must both stay visible.
    for i, (name, r) in enumerate(responses.items()):
        ax.plot(r.t, r.output, _STYLES[i % len(_STYLES)], lw=2.2 - 0.6 * (i % 3), label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"joint {leg} angle (deg)")
    ax.set_title(f"{_FIG.get(leg, 'Figs. 12–13')}: tracking of joint {leg}")
    ax.legend()
    return fig


def error_figure(responses: Mapping[str, ServoResponse], ax: Any = None) -> Figure:
    """Tracking errors of several (controller, joint) runs: the paper's Fig. 14."""
    fig, ax = _fig_ax(ax)
    for i, (name, r) in enumerate(responses.items()):
        ax.plot(r.t, r.error, _STYLES[i % len(_STYLES)], lw=2.2 - 0.6 * (i % 2), label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tracking error θ − r (deg)")
    ax.set_title("Fig. 14: tracking error of each joint")
    ax.legend()
    return fig
