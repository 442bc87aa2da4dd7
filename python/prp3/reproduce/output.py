"""Writing a run's files safely: everything goes to a staging folder beside the target and
is moved into place only when complete, so a failed run leaves nothing half-written."""

from __future__ import annotations

import os
import shutil
import signal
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


#: The file that marks a staging folder as prp3's; it holds the writing process's id.
MARKER = ".prp3-staging"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def sweep_stale(out: Path) -> list[Path]:
    """Remove the staging folders ``.OUT.XXXXXXXX`` beside ``out`` that an earlier run
    killed by SIGKILL left: only those marked as prp3's whose process is gone."""
    removed: list[Path] = []
    parent = out.resolve().parent
    if not parent.is_dir():
        return removed
    for stage in parent.glob(f".{out.name}.*"):
        marker = stage / MARKER
        try:
            pid = int(marker.read_text().strip())
        except (OSError, ValueError):
            continue  # not prp3's (or not readable): left alone
        if pid != os.getpid() and not _alive(pid):
            shutil.rmtree(stage, ignore_errors=True)
            removed.append(stage)
    return removed


@contextmanager
def staged(out: Path, force: bool) -> Iterator[Path]:
    """Yield a staging folder; on success replace ``out`` with it, on failure remove it."""
    check_target(out, force)
    parent = out.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        sweep_stale(out)
        stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=parent))
        stage.chmod(0o755)
        (stage / MARKER).write_text(str(os.getpid()))
    except OSError as exc:
        raise OutputError(f"--out {out}: cannot create it ({exc.strerror})") from exc
    try:
        yield stage
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    with _signals_deferred():  # the move into place is not to be cut in half
        (stage / MARKER).unlink()
        if out.exists():
            shutil.rmtree(out)
        os.replace(stage, out)


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM until the block is done, then act on the first one."""
    caught: list[signal.Signals] = []
    kinds = (signal.SIGINT, signal.SIGTERM)
    try:
        old = {k: signal.signal(k, lambda signum, frame: caught.append(signal.Signals(signum))) for k in kinds}
    except ValueError:  # not the main thread: signals go to the main thread anyway
        yield
        return
    try:
        yield
    finally:
        for k, handler in old.items():
            signal.signal(k, handler)
    if caught:
        handler = old[caught[0]]
        if callable(handler):
            handler(caught[0], None)
        elif handler == signal.SIG_DFL:
            signal.raise_signal(caught[0])
