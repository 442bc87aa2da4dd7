"""Faults: a sweep out of memory (an address-space limit, as ``ulimit -v``) and out of
disk (a 1 MiB tmpfs in the test's own mount namespace, where ``unshare`` may make one;
skipped otherwise). Either must end without a Python traceback, naming what ran out, and
the checkpoint must resume to the very samples of an undisturbed run: no finished sample
lost, no half-written chunk."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux limits and namespaces")

ARGS = ["sweep", "--study", "gate", "--samples", "8192", "--chunk-size", "256", "--no-plots", "--quiet", "--out", "o"]

#: Sets the address-space limit to what the process already maps plus ``argv[1]`` MiB,
#: once prp3 is imported, then runs the command: the sweep is what runs out.
LIMITED = textwrap.dedent(
    """
    import resource, sys
    import numpy, prp3.cli, prp3.sweep
    with open("/proc/self/status") as f:
        vm = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmSize"))
    limit = vm + (int(sys.argv[1]) << 20)
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    sys.exit(prp3.cli.main(sys.argv[2:]))
    """
)


def _prp3(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "prp3", *args], cwd=cwd, capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> str:
    cwd = tmp_path_factory.mktemp("reference")
    done = _prp3(ARGS, cwd)
    assert done.returncode == 0, done.stderr
    return (cwd / "o" / "results.csv").read_text()


def _resumes_to(cwd: Path, reference: str) -> None:
    assert not list((cwd / "o" / "checkpoint").glob("*.tmp")), "a half-written chunk was left"
    done = _prp3(ARGS, cwd)
    assert done.returncode == 0, done.stderr
    assert (cwd / "o" / "results.csv").read_text() == reference


def test_a_sweep_out_of_memory_stops_clearly_and_resumes(tmp_path: Path, reference: str) -> None:
    half = [a if a != "8192" else "4096" for a in ARGS]
    failed = 0
    for mib in (24, 12, 8, 6, 4):  # around what the sweep's threads need to start
        cwd = tmp_path / f"m{mib}"
        cwd.mkdir()
        first = _prp3(half, cwd)  # finished samples, before memory runs out
        assert first.returncode == 0, first.stderr
        kept = sorted(p.read_bytes() for p in (cwd / "o" / "checkpoint").glob("chunk-*.json"))
        run = subprocess.run(
            [sys.executable, "-c", LIMITED, str(mib), *ARGS], cwd=cwd, capture_output=True, text=True, timeout=600
        )
        assert "Traceback" not in run.stderr, run.stderr
        if run.returncode != 0:
            failed += 1
            # prp3's own line: the room a sweep call asks for first, a MemoryError in
            # Python, threads that cannot start. (Rust aborts on a failed allocation.)
            lines = run.stderr.strip().splitlines()
            assert run.returncode == 2 and len(lines) == 1, run.stderr
            assert "out of memory" in lines[0] or "cannot start the" in lines[0], lines[0]
        now = sorted(p.read_bytes() for p in (cwd / "o" / "checkpoint").glob("chunk-*.json"))
        assert all(k in now for k in kept), "a finished chunk was lost"
        _resumes_to(cwd, reference)
    if not failed:
        pytest.skip("the address-space limit never stopped the sweep on this machine")


def _can_mount_tmpfs(where: Path) -> bool:
    if shutil.which("unshare") is None:
        return False
    probe = subprocess.run(
        ["unshare", "-rm", "sh", "-c", f"mount -t tmpfs -o size=1m tmpfs {where}"], capture_output=True, text=True
    )
    return probe.returncode == 0


def test_a_sweep_on_a_full_disk_stops_clearly_and_resumes(tmp_path: Path, reference: str) -> None:
    disk = tmp_path / "disk"
    disk.mkdir()
    if not _can_mount_tmpfs(disk):
        pytest.skip("no user namespace to mount a small tmpfs in")
    saved = tmp_path / "saved"
    # Inside the namespace: a 1 MiB disk that ~10 of the 32 chunks fill; the checkpoint is
    # copied out before the namespace (and its disk) ends.
    script = (
        f"mount -t tmpfs -o size=1m tmpfs {disk} && cd {disk} && "
        f"{sys.executable} -m prp3 {' '.join(ARGS)}; code=$?; cp -a {disk}/o {saved}; exit $code"
    )
    run = subprocess.run(
        ["unshare", "-rm", "sh", "-c", script], capture_output=True, text=True, timeout=600, env=dict(os.environ)
    )
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2, run.stderr
    assert len(lines) == 1 and "Traceback" not in run.stderr, run.stderr
    assert "No space left on device" in lines[0] and "rerun the same command to resume" in lines[0], lines[0]
    chunks = list((saved / "checkpoint").glob("chunk-*.json"))
    assert 0 < len(chunks) < 32
    cwd = tmp_path / "resume"
    cwd.mkdir()
    shutil.copytree(saved, cwd / "o")
    _resumes_to(cwd, reference)
