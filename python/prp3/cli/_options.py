"""What the subcommands share: whether figures can be drawn, and whether to show progress."""

from __future__ import annotations

import importlib.util
import sys


def has_matplotlib() -> bool:
    """Whether matplotlib can be imported (found without importing it: it is slow)."""
    try:
        return importlib.util.find_spec("matplotlib") is not None
    except (ImportError, ValueError):  # a broken install, or one blocked in sys.modules
        return False


def plots(command: str, no_plots: bool) -> bool:
    """Whether ``command`` draws its figures: not under ``--no-plots``, and not without
    matplotlib, which it then says in one line on stderr (the results are still written).
    When it draws, matplotlib is imported here, at the start."""
    if no_plots:
        return False
    if has_matplotlib():
        from ..plot import require_matplotlib

        require_matplotlib()  # now: Ctrl-C during a late import of it could abort Python
        return True
    print(
        f"prp3 {command}: matplotlib is not installed, writing the results without figures "
        "(pip install 'prp3[plot]' for them)",
        file=sys.stderr,
    )
    return False


def progress(quiet: bool) -> bool:
    """Progress on a terminal only: never in pipes, logs or under ``--quiet``."""
    return not quiet and sys.stderr.isatty()
