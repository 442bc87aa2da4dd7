"""Session setup: the surface cache lives in a temporary folder, never the user's."""

from __future__ import annotations

import atexit
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

# Set before prp3 runs anything, and inherited by the examples' subprocesses.
if "PRP3_CACHE_DIR" not in os.environ:
    _cache = tempfile.mkdtemp(prefix="prp3-test-cache-")
    os.environ["PRP3_CACHE_DIR"] = _cache
    atexit.register(shutil.rmtree, _cache, ignore_errors=True)


@pytest.fixture(scope="session")
def reproduced(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One full ``prp3 reproduce`` run, shared by the tests that read its files."""
    root = tmp_path_factory.mktemp("reproduce")
    proc = subprocess.run(
        [sys.executable, "-m", "prp3", "reproduce", "--out", "out"],
        cwd=root,
        env=dict(os.environ, MPLBACKEND="Agg"),
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr
    return root / "out"
