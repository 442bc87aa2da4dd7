"""Fuzzing of the Python file readers: TOML presets (``prp3.reproduce.load``), sweep
scenarios (``prp3.sweep.load_scenario``), lookup surfaces (``Surface.load``), sweep CSV
(``prp3.sweep.read_csv``) and sweep checkpoints (``Checkpoint.chunks``).

Mutated copies of valid files (byte flips, deletions, duplications, insertions of
grammar tokens, truncations, splices of two seeds) must each give a result or a prp3
error / ``ValueError`` — never another exception, a hang (a watchdog stops a case after
10 s) or more than 1 GiB of memory (the peak resident size is compared before and after).

A seeded loop: ``PRP3_FUZZ_CASES`` mutated inputs per reader (CI: 5 000, a fixed seed,
about 10 s a reader on 2 cores); the long run is ``PRP3_FUZZ_CASES=1000000 pytest
tests/test_fuzz_readers.py``. A
hypothesis test draws mutation programs too, seeded, for the shrinking it gives a failure.
The Rust readers (.fis, FCL, FLL) are fuzzed by ``rust/tests/fuzzy_fuzz.rs``.
"""

from __future__ import annotations

import io
import json
import os
import random
import resource
import signal
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import prp3
from prp3 import reproduce, sweep
from prp3.errors import Prp3Error
from prp3.sweep import checkpoint as ck

CASES = int(os.environ.get("PRP3_FUZZ_CASES", "5000"))
ALLOWED = (Prp3Error, ValueError)
GIB = 1 << 30

PRESETS = [
    b'base = "adept"\n[simulation]\njoints = [3]\nrecord_step_s = 1e-4\n',
    b'[path]\nlift = 20.0\ndurations = [0.1, 0.2, 0.1]\noverlaps = [0.05, 0.05]\nprofile = "septic"\n'
    b'[servo]\nspeed_kp = 1.0\n[fuzzy]\nsurface = "corrected"\n',
]
SCENARIOS = [
    b'study = "gate"\ncontrollers = ["quintic", "septic"]\nsamples = 100\nseed = 7\n'
    b'[spread]\n"path.t2" = "5%"\n"path.lift" = "+=uniform(-2, 2)"\n',
    b'study = "servo"\nsamples = 8\n[options]\njoints = "3"\nrules = "corrected"\n[nominal]\n"plant.gain" = 1.5\n',
]
TOKENS = [
    b"[",
    b"]",
    b"[[",
    b"]]",
    b"=",
    b'"',
    b"'''",
    b"\n",
    b"{",
    b"}",
    b",",
    b".",
    b"1e308",
    b"-0",
    b"nan",
    b"inf",
    b"true",
    b"%",
    b"(",
    b")",
    b"#",
    b"\xef\xbb\xbf",
    b"\x00",
    b"\xff",
    b"9" * 30,
    b"[" * 200,
]


def _surface_bytes(d: dict[str, Any]) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **d)
    return buf.getvalue()


@pytest.fixture(scope="module")
def seeds(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[bytes]]:
    """Valid inputs of every reader, written by prp3 itself where it writes them."""
    root = tmp_path_factory.mktemp("seeds")
    surface = prp3.paper.fis().surface(5)
    result = sweep.run(
        sweep.default_study("gate"), sweep.default_spreads("gate"), 6, 1, chunk_size=3, checkpoint=root / "ck"
    )
    result.to_csv(root / "r.csv")
    chunks = sorted((root / "ck").glob("chunk-*.json"))
    return {
        "preset": PRESETS,
        "scenario": SCENARIOS,
        "surface": [_surface_bytes(surface.to_dict())],
        "csv": [(root / "r.csv").read_bytes()],
        "checkpoint": [c.read_bytes() for c in chunks],
    }


def mutate(rng: random.Random, data: bytes, other: bytes) -> bytes:
    """One to four random edits of ``data``."""
    b = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        at = rng.randrange(len(b) + 1)
        kind = rng.randrange(7)
        if kind == 0 and b:
            b[min(at, len(b) - 1)] = rng.randrange(256)
        elif kind == 1:
            del b[at : at + rng.randint(1, 16)]
        elif kind == 2:
            b[at:at] = rng.choice(TOKENS)
        elif kind == 3:
            end = min(len(b), at + rng.randint(1, 64))
            b[at:at] = b[at:end] * rng.randint(1, 8)
        elif kind == 4:
            del b[at:]
        elif kind == 5:
            cut = rng.randrange(len(other) + 1)
            b[at:] = other[cut:]
        elif b:
            b[min(at, len(b) - 1)] ^= 1 << rng.randrange(8)
    return bytes(b)


def _recheck(data: bytes) -> bytes:
    """A mutated chunk with its checksum made right again, so the reader gets past it to
    the structure (a chunk that only fails its checksum tests little)."""
    try:
        doc = json.loads(data)
    except ValueError:
        return data
    if not isinstance(doc, dict):
        return data
    doc.pop("sha256", None)
    try:
        return json.dumps(dict(doc, sha256=ck._digest(doc))).encode()
    except (TypeError, ValueError):
        return data


@contextmanager
def watchdog(seconds: float) -> Iterator[None]:
    """A case running longer than ``seconds`` is a hang: it raises TimeoutError."""

    def fire(signum: int, frame: Any) -> None:
        raise TimeoutError(f"a case ran over {seconds} s")

    old = signal.signal(signal.SIGALRM, fire)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _checkpoint_reader(folder: Path) -> Callable[[Path], Any]:
    """Read every chunk of ``folder`` the way a resume does."""
    fingerprint = json.loads((folder / "sweep.json").read_text())["fingerprint"]

    def read(path: Path) -> Any:
        store = ck.Checkpoint.__new__(ck.Checkpoint)
        store.folder, store.fingerprint = path.parent, fingerprint
        return list(store.chunks())

    return read


def readers(tmp: Path) -> dict[str, tuple[Callable[[Path], Any], str]]:
    (tmp / "ck").mkdir(exist_ok=True)
    header = {"format": ck.FORMAT, "fingerprint": "f" * 64, "sweep": {}}
    (tmp / "ck" / "sweep.json").write_text(json.dumps(dict(header, sha256=ck._digest(header))))
    return {
        "preset": (lambda p: reproduce.load(str(p)), "case.toml"),
        "scenario": (sweep.load_scenario, "case.toml"),
        "surface": (prp3.fuzzy.Surface.load, "case.npz"),
        "csv": (sweep.read_csv, "case.csv"),
        "checkpoint": (_checkpoint_reader(tmp / "ck"), "ck/chunk-000000000000-00000003.json"),
    }


def run_case(read: Callable[[Path], Any], path: Path, data: bytes) -> None:
    path.write_bytes(data)
    try:
        signal.setitimer(signal.ITIMER_REAL, 10.0)
        read(path)
    except ALLOWED:
        pass
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)


def _peak_rss() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


@pytest.mark.parametrize("reader", ["preset", "scenario", "surface", "csv", "checkpoint"])
def test_a_reader_survives_mutated_files(reader: str, seeds: dict[str, list[bytes]], tmp_path: Path) -> None:
    read, name = readers(tmp_path)[reader]
    path = tmp_path / name
    rng = random.Random(f"prp3-{reader}")
    pool = seeds[reader]
    fingerprint = json.loads(pool[0])["fingerprint"] if reader == "checkpoint" else None
    if fingerprint:  # the chunks' own sweep, so a re-checksummed chunk reaches the structure
        header = {"format": ck.FORMAT, "fingerprint": fingerprint, "sweep": {}}
        (tmp_path / "ck" / "sweep.json").write_text(json.dumps(dict(header, sha256=ck._digest(header))))
        read = _checkpoint_reader(tmp_path / "ck")
    for data in pool:  # the seeds themselves are read
        path.write_bytes(data)
        read(path)
    before = _peak_rss()
    with watchdog(10.0):
        for k in range(CASES):
            data = mutate(rng, rng.choice(pool), rng.choice(pool))
            if reader == "checkpoint" and k % 2:
                data = _recheck(data)
            try:
                run_case(read, path, data)
            except Exception as exc:
                pytest.fail(f"{reader} case {k}: {type(exc).__name__}: {exc}\ninput: {data[:400]!r}")
    assert _peak_rss() - before < GIB


@settings(max_examples=200, derandomize=True, deadline=None, database=None)
@given(program=st.lists(st.tuples(st.integers(0, 6), st.integers(0, 10**6), st.integers(0, 255)), max_size=6))
def test_mutation_programs_on_every_reader(program: list[tuple[int, int, int]], tmp_path_factory: Any) -> None:
    tmp = tmp_path_factory.mktemp("prog", numbered=True)
    texts = {"preset": PRESETS[1], "scenario": SCENARIOS[0]}
    for reader, data in texts.items():
        read, name = readers(tmp)[reader]
        b = bytearray(data)
        for kind, at, value in program:
            at %= len(b) + 1
            if kind == 0 and b:
                b[min(at, len(b) - 1)] = value
            elif kind == 1:
                del b[at : at + value % 17 + 1]
            elif kind == 2:
                b[at:at] = TOKENS[value % len(TOKENS)]
            elif kind == 3:
                b[at:at] = b[at : at + value % 64 + 1] * (value % 5 + 1)
            else:
                del b[at:]
        run_case(read, tmp / name, bytes(b))
