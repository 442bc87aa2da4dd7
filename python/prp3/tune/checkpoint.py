"""Checkpoints of an optimisation: every costed candidate, one JSON line each (floats as
hex, so a replay gives the same bits). DE is deterministic for a seed, so rerunning the
same call asks for the same candidates in the same order and the cached ones cost nothing:
an interrupted run resumes where it stopped."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import IO, Any

from .._core import __version__
from ..sweep.checkpoint import CheckpointError
from .evaluate import Outcome

__all__ = ["Cache", "CheckpointError"]

Key = tuple[float, ...]


def _error(path: Path, why: str) -> CheckpointError:
    err = CheckpointError(f"checkpoint {path}: {why}")
    err.path = str(path)
    return err


class Cache:
    """Costed candidates by parameter vector, mirrored to a file when given one."""

    def __init__(self, path: Path | None, fingerprint: str) -> None:
        self.path, self.fingerprint = path, fingerprint
        self.table: dict[Key, Outcome] = {}
        self._file: IO[str] | None = None

    @classmethod
    def open(cls, path: str | Path | None, settings: dict[str, Any]) -> Cache:
        """A cache for ``settings`` (what decides every cost), loaded from ``path`` if it
        exists; a checkpoint of other settings is refused."""
        blob = json.dumps({"settings": settings, "prp3": __version__}, sort_keys=True, default=repr)
        cache = cls(None if path is None else Path(path), hashlib.sha256(blob.encode()).hexdigest())
        if cache.path is None:
            return cache
        if cache.path.exists():
            cache._load()
        else:
            cache.path.parent.mkdir(parents=True, exist_ok=True)
            cache.path.write_text(json.dumps({"fingerprint": cache.fingerprint}) + "\n")
        cache._file = cache.path.open("a")
        return cache

    def _load(self) -> None:
        assert self.path is not None
        lines = self.path.read_text().splitlines()
        try:
            head = json.loads(lines[0]) if lines else {}
        except json.JSONDecodeError:
            raise _error(self.path, "not a prp3 tune checkpoint") from None
        if head.get("fingerprint") != self.fingerprint:
            raise _error(
                self.path,
                "written by a different optimisation (settings, reference or prp3 version); "
                "remove it or use another --out",
            )
        for line in lines[1:]:
            try:
                d = json.loads(line)
                key = tuple(float.fromhex(v) for v in d["x"])
                self.table[key] = Outcome(float.fromhex(d["cost"]), bool(d["feasible"]), str(d["reason"]))
            except (json.JSONDecodeError, KeyError, ValueError, TypeError):
                break  # a line cut short by an interrupt: the rest is recomputed

    def get(self, x: Key) -> Outcome | None:
        return self.table.get(x)

    def put(self, fresh: dict[Key, Outcome]) -> None:
        """Add costed candidates (and append them to the file)."""
        self.table.update(fresh)
        if self._file is None or not fresh:
            return
        for x, o in fresh.items():
            row = {"x": [v.hex() for v in x], "cost": o.cost.hex(), "feasible": o.feasible, "reason": o.reason}
            self._file.write(json.dumps(row) + "\n")
        self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
