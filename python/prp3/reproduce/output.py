"""Writing a run's files safely: everything goes to a staging folder beside the target and
is moved into place only when complete, so a failed run leaves nothing half-written."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ..errors import Prp3Error


class OutputError(Prp3Error, ValueError):
    """The output folder cannot be used (exists and is not empty, or is not writable)."""


def check_target(out: Path, force: bool) -> None:
    """Refuse a non-empty ``out`` unless ``force``; refuse a parent we cannot write to."""
    if out.exists():
        if not out.is_dir():
            raise OutputError(f"--out {out}: exists and is not a folder")
        if any(out.iterdir()) and not force:
            raise OutputError(f"--out {out}: folder is not empty (use --force to replace its contents)")
    parent = out.resolve().parent
    probe = parent
    while not probe.exists():
        probe = probe.parent
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(f"--out {out}: {probe} is not writable")


@contextmanager
def staged(out: Path, force: bool) -> Iterator[Path]:
    """Yield a staging folder; on success replace ``out`` with it, on failure remove it."""
    check_target(out, force)
    parent = out.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=parent))
        stage.chmod(0o755)
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot create it ({exc.strerror})") from exc
    try:
        yield stage
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    if out.exists():
        shutil.rmtree(out)
    os.replace(stage, out)
