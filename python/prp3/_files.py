"""Reading a user's file without trusting its size: a device or a pipe (``/dev/zero``) has
none to check first, and a file of gigabytes must not be read into memory to the end."""

from __future__ import annotations

from pathlib import Path

#: The largest text file prp3 reads (a fuzzy system, a preset, a sweep scenario), bytes.
MAX_TEXT_BYTES = 16 << 20


def read_at_most(path: Path, limit: int = MAX_TEXT_BYTES) -> bytes:
    """The first ``limit + 1`` bytes of ``path`` at most: longer than ``limit`` means the
    file is over the limit (the caller says so, naming its parameter)."""
    with path.open("rb") as f:
        return f.read(limit + 1)
