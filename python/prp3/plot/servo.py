"""Plots of the servo simulation: the paper's Figs. 12–14."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, cast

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


def _difference_panels(plt: Any, ax: Any) -> tuple[Figure, Any, Any]:
    """A main panel and a shorter difference panel below it (or ``ax`` alone)."""
    if ax is not None:
        return ax.figure, ax, None
    fig, (top, bottom) = plt.subplots(
        2, 1, sharex=True, figsize=(6.4, 5.2), gridspec_kw={"height_ratios": [3, 1.4]}, layout="constrained"
    )
    return fig, top, bottom


def _plot_difference(ax: Any, pairs: list[tuple[str, Any, Any, Any]]) -> None:
    """``ax``: each (label, t, fuzzy, pi) as fuzzy − pi, deg."""
    for i, (label, t, a, b) in enumerate(pairs):
        ax.plot(t, a - b, "-", color=f"C{i}", lw=1.0, label=label)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_ylabel("fuzzy PI − PI (deg)")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
    ax.grid(True, alpha=0.3)
    if len(pairs) > 1:
        ax.legend(fontsize="small")


def tracking_figure(responses: Mapping[str, ServoResponse], leg: int = 3, ax: Any = None) -> Figure:
    """Reference and outputs of several controllers for one joint: the paper's Fig. 12
    (leg 3) or Fig. 13 (leg 1). ``responses`` maps a label to a response; when there are
    two on one time grid (and no ``ax``), a lower panel shows the second minus the first,
    since the curves of the PI and the fuzzy PI lie on each other."""
    plt = require_matplotlib()
    fig, ax, diff = _difference_panels(plt, ax)
    first = next(iter(responses.values()))
    ax.plot(first.t, first.reference, "k--", lw=1.0, label="reference")
    # Later curves dashed and thinner: curves that coincide must both stay visible.
    for i, (name, r) in enumerate(responses.items()):
        ax.plot(r.t, r.output, _STYLES[i % len(_STYLES)], lw=2.2 - 0.6 * (i % 3), label=name)
    ax.set_ylabel(f"joint {leg} angle (deg)")
    ax.set_title(f"{_FIG.get(leg, 'Figs. 12–13')}: tracking of joint {leg}")
    ax.grid(True, alpha=0.3)
    ax.legend()
    rs = list(responses.values())
    if diff is not None and len(rs) >= 2 and rs[0].t.shape == rs[1].t.shape:
        _plot_difference(diff, [("", rs[1].t, rs[1].output, rs[0].output)])
        diff.set_ylabel(f"{list(responses)[1]} − {list(responses)[0]} (deg)")
    elif diff is not None:
        diff.set_visible(False)
    (diff if diff is not None and diff.get_visible() else ax).set_xlabel("t (s)")
    return fig


def error_figure(responses: Mapping[str, ServoResponse], ax: Any = None) -> Figure:
    """Tracking errors of several (controller, joint) runs: the paper's Fig. 14. Labels
    "PI, joint N" and "fuzzy PI, joint N" pair up in a lower panel of their difference."""
    plt = require_matplotlib()
    fig, ax, diff = _difference_panels(plt, ax)
    # One colour per joint (the text after ", "), one style per controller within it.
    groups: dict[str, int] = {}
    for name, r in responses.items():
        joint = name.split(", ")[-1]
        seen = groups.setdefault(joint, 0)
        groups[joint] = seen + 1
        colour = f"C{list(groups).index(joint)}"
        ax.plot(r.t, r.error, _STYLES[seen % len(_STYLES)], color=colour, lw=2.6 - 1.2 * (seen % 2), label=name)
    ax.set_ylabel("tracking error θ − r (deg)")
    ax.set_title("Fig. 14: tracking error of each joint")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    pairs = []
    for name, r in responses.items():
        if name.startswith("fuzzy PI, "):
            pi = responses.get("PI, " + name.removeprefix("fuzzy PI, "))
            if pi is not None and pi.t.shape == r.t.shape:
                pairs.append((name.removeprefix("fuzzy PI, "), r.t, r.error, pi.error))
    if diff is not None and pairs:
        _plot_difference(diff, pairs)
    elif diff is not None:
        diff.set_visible(False)
    (diff if diff is not None and diff.get_visible() else ax).set_xlabel("t (s)")
    return fig


def gains_figure(resp: ServoResponse, fine: ServoResponse | None = None, window: float = 1e-4) -> Figure:
    """The fuzzy PI's gains K_P(t) and K_I(t), each on its own axis; with ``fine`` (the same
    run recorded finely, e.g. every 10⁻⁶ s) a right column zooms on ``window`` s where its
    K_P swings most, resolving the limit cycle that a coarse recording shows as a band."""
    plt = require_matplotlib()
    cols = 2 if fine is not None else 1
    fig, axes = plt.subplots(2, cols, figsize=(6.4 * (1 + 0.7 * (cols - 1)), 4.8), squeeze=False, layout="constrained")
    for row, (name, data) in enumerate((("K_P", resp.kp), ("K_I", resp.ki))):
        ax = axes[row][0]
        ax.plot(resp.t, data, lw=0.6, color=f"C{row}")
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    axes[0][0].set_title("whole run")
    axes[1][0].set_xlabel("t (s)")
    if fine is not None:
        t0 = _busiest_window(fine, window)
        zoom = (fine.t >= t0) & (fine.t < t0 + window)
        for row, data in enumerate((fine.kp, fine.ki)):
            ax = axes[row][1]
            ax.plot((fine.t[zoom] - t0) * 1e6, data[zoom], ".-", ms=2.5, lw=0.7, color=f"C{row}")
            ax.grid(True, alpha=0.3)
            for a in (axes[row][0],):
                a.axvspan(t0, t0 + window, color="0.85", zorder=0)
        axes[0][1].set_title(f"zoom: {window * 1e6:.0f} µs from t = {t0:.4f} s")
        axes[1][1].set_xlabel(f"t − {t0:.4f} s (µs)")
    fig.suptitle("Fuzzy-PI speed gains")
    return cast("Figure", fig)


def _busiest_window(resp: ServoResponse, window: float) -> float:
    """Start of the ``window``-long stretch where K_P moves most (its summed |ΔK_P|)."""
    step = float(resp.t[1] - resp.t[0]) if len(resp) > 1 else window
    n = max(1, int(round(window / step)))
    moves = abs(resp.kp[1:] - resp.kp[:-1])
    if len(moves) < n:
        return float(resp.t[0])
    sums = moves.cumsum()
    totals = sums[n - 1 :] - sums[: len(sums) - n + 1] + moves[: len(sums) - n + 1]
    return float(resp.t[int(totals.argmax())])
