"""Checkpoints: a folder holding a header (what the sweep is) and one file per completed
chunk, each written atomically (temporary file, then rename) and carrying a SHA-256 of its
content. Resuming reads every chunk back bit-exact (floats stored as hex) and skips those
samples; a chunk or header that fails its checksum, or that belongs to another sweep
(other seed, study, perturbations or prp3 version), is refused with a clear message.

The fingerprint cannot see a change of the model inside one version (a development build,
a fix that moves a method's bits), so a resume also evaluates the first stored sample
again and refuses the folder unless it comes out bit for bit as stored: stored and new
samples are then known to come from the same model, never mixed."""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from .._core import __version__
from ..errors import Prp3Error

__all__ = ["Checkpoint", "CheckpointError"]

FORMAT = "prp3-sweep-checkpoint/1"

#: One evaluated chunk: samples (u64), drawn (n, p), metrics (n, c·m), failures
#: [(sample, controller index, kind, message)].
Chunk = tuple[np.ndarray, np.ndarray, np.ndarray, list[tuple[int, int, str, str]]]


class CheckpointError(Prp3Error, ValueError):
    """A checkpoint that is corrupt or belongs to another sweep; ``path`` names it."""

    path: str


def _error(path: Path, why: str) -> CheckpointError:
    err = CheckpointError(f"refusing checkpoint {path}: {why}. Delete it or choose another folder to start over.")
    err.path = str(path)
    return err


def _digest(payload: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


def _write_atomic(path: Path, payload: dict[str, Any]) -> None:
    doc = dict(payload, sha256=_digest(payload))
    tmp = path.with_suffix(path.suffix + ".tmp")
    try:
        with tmp.open("w") as fh:
            json.dump(doc, fh, allow_nan=False)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        # A full disk or a signal mid-write: no half file is left to be read back.
        tmp.unlink(missing_ok=True)
        raise


def _read_verified(path: Path) -> dict[str, Any]:
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise _error(path, f"unreadable ({exc})") from None
    if not isinstance(doc, dict) or "sha256" not in doc:
        raise _error(path, "not a prp3 checkpoint file")
    digest = doc.pop("sha256")
    if _digest(doc) != digest:
        raise _error(path, "checksum mismatch (the file is corrupt)")
    return doc


class Checkpoint:
    """The checkpoint folder of one sweep, identified by its ``fingerprint``."""

    def __init__(self, folder: str | Path, fingerprint: str, describe: dict[str, Any]) -> None:
        self.folder = Path(folder)
        self.fingerprint = fingerprint
        header = self.folder / "sweep.json"
        if header.exists():
            doc = _read_verified(header)
            if doc.get("format") != FORMAT:
                raise _error(header, f"format {doc.get('format')!r}, expected {FORMAT!r}")
            if doc.get("fingerprint") != fingerprint:
                raise _error(header, _difference(doc.get("sweep", {}), describe))
        else:
            self.folder.mkdir(parents=True, exist_ok=True)
            _write_atomic(header, {"format": FORMAT, "fingerprint": fingerprint, "sweep": describe})

    def chunks(self) -> Iterator[Chunk]:
        """Every stored chunk, verified."""
        for path in sorted(self.folder.glob("chunk-*.json")):
            doc = _read_verified(path)
            if doc.get("fingerprint") != self.fingerprint:
                raise _error(path, "the chunk belongs to another sweep")
            try:
                n, p, q = doc["n"], doc["p"], doc["q"]
                samples = np.array(doc["samples"], dtype=np.uint64)
                drawn = np.array([float.fromhex(x) for x in doc["drawn"]]).reshape(n, p)
                metrics = np.array([float.fromhex(x) for x in doc["metrics"]]).reshape(n, q)
                failures = [(int(a), int(b), str(c), str(d)) for a, b, c, d in doc["failures"]]
            except (KeyError, ValueError, TypeError, OverflowError, AttributeError) as exc:
                raise _error(path, f"malformed chunk ({exc})") from None
            if samples.shape != (n,):
                raise _error(path, "malformed chunk (sample count)")
            yield samples, drawn, metrics, failures

    def verify(self, stored: Chunk, fresh: Chunk) -> None:
        """Refuse the folder unless ``fresh`` (the first sample of ``stored``, evaluated
        again by this build) has the stored sample's bits: drawn values, metrics and
        failures."""
        sample = int(stored[0][0])
        if len(fresh[0]) != 1 or int(fresh[0][0]) != sample:
            raise Prp3Error(f"internal error: the resume check evaluated {fresh[0]!r}, not sample {sample}")
        pairs = (("drawn values", stored[1][0], fresh[1][0]), ("metrics", stored[2][0], fresh[2][0]))
        for what, old, new in pairs:
            old, new = np.asarray(old, dtype=np.float64), np.asarray(new, dtype=np.float64)
            if old.tobytes() != new.tobytes():
                k = int(np.flatnonzero(old.view(np.uint64) != new.view(np.uint64))[0])
                raise _error(
                    self.folder,
                    f"sample {sample} no longer reproduces with this build of prp3 ({what}[{k}] is "
                    f"{new[k]!r}, the checkpoint holds {old[k]!r}): the model changed since it was written, "
                    "and resuming would mix results of two models",
                )
        old_f = sorted(f for f in stored[3] if f[0] == sample)
        new_f = sorted(fresh[3])
        if old_f != new_f:
            raise _error(
                self.folder,
                f"sample {sample} no longer reproduces with this build of prp3 (failures {new_f!r}, "
                f"the checkpoint holds {old_f!r}): the model changed since it was written",
            )

    def save(self, chunk: Chunk) -> None:
        """Store one chunk (no-op for an empty one)."""
        samples, drawn, metrics, failures = chunk
        if len(samples) == 0:
            return
        n = len(samples)
        payload = {
            "fingerprint": self.fingerprint,
            "n": n,
            "p": int(drawn.shape[1]),
            "q": int(metrics.shape[1]),
            "samples": [int(s) for s in samples],
            "drawn": [float.hex(float(x)) for x in drawn.reshape(-1)],
            "metrics": [float.hex(float(x)) for x in metrics.reshape(-1)],
            "failures": [list(f) for f in failures],
        }
        _write_atomic(self.folder / f"chunk-{int(samples[0]):012d}-{n:08d}.json", payload)


def _difference(old: dict[str, Any], new: dict[str, Any]) -> str:
    for key, what in (
        ("seed", "seed"),
        ("study", "study"),
        ("perturbations", "perturbations"),
        ("prp3", "prp3 version"),
    ):
        if old.get(key) != new.get(key):
            return f"it holds a sweep with another {what} ({old.get(key)!r}, not {new.get(key)!r})"
    return "it holds another sweep"


def describe(study: Any, perturbations: Any, seed: int) -> dict[str, Any]:
    """The header's human-readable description of a sweep."""
    return {
        "seed": int(seed),
        "study": study.to_dict(),
        "perturbations": [str(p) for p in perturbations],
        "prp3": __version__,
    }
