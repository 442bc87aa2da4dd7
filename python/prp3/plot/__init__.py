"""Plots (needs the optional ``matplotlib`` extra: ``pip install 'prp3[plot]'``).

Each function takes an optional ``ax`` (or ``axes``) to draw into and returns the figure;
figure titles carry the paper's figure numbers.
"""

from __future__ import annotations

from typing import Any


def require_matplotlib() -> Any:
    """Import matplotlib.pyplot, with a clear message when it is missing."""
    try:
        import matplotlib

        if matplotlib.get_backend().lower() not in ("agg",) and not _interactive():
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("prp3's plots need matplotlib: pip install 'prp3[plot]'") from exc
    return plt


def axes_list(name: str, axes: Any, count: int) -> list[Any]:
    """``axes`` (one matplotlib Axes or a sequence of them) as a list of at least
    ``count``; anything else is an InvalidParameterError naming ``name``."""
    import numpy as np

    from .._arrays import _invalid, _what

    if isinstance(axes, (str, bytes)):
        raise _invalid(name, _what(axes), f"{count} matplotlib Axes")
    flat = list(np.atleast_1d(np.asarray(axes, dtype=object)).reshape(-1))
    if len(flat) < count or not all(hasattr(a, "figure") and hasattr(a, "plot") for a in flat):
        raise _invalid(name, _what(axes), f"{count} matplotlib Axes")
    return flat


def _interactive() -> bool:
    import sys

    return hasattr(sys, "ps1") or "ipykernel" in sys.modules
