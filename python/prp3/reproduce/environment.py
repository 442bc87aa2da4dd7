"""Where and with what a report was made: its footer."""

from __future__ import annotations

import datetime
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

from .. import __version__


def git_commit(where: Path | None = None) -> str | None:
    """The commit of the git checkout prp3 runs from (None: an installed wheel, or no git)."""
    here = where or Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "--short=12", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    sha = out.stdout.strip()
    return sha if out.returncode == 0 and sha else None


def footer_lines(now: datetime.datetime | None = None) -> list[str]:
    """The date, prp3's version and commit, and the Python, numpy and platform versions."""
    when = (now or datetime.datetime.now(datetime.timezone.utc)).strftime("%Y-%m-%d %H:%M UTC")
    commit = git_commit()
    made = f"Made {when} by prp3 {__version__}" + (f" (git commit {commit})" if commit else "")
    python = f"Python {platform.python_version()} ({sys.implementation.name})"
    return [made + ".", f"{python}, numpy {np.__version__}, {platform.platform()}."]
