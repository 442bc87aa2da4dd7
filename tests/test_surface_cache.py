"""The lookup-surface cache: a second process reads the first one's table from disk, a
corrupt or foreign file is rebuilt, and PRP3_NO_CACHE turns it off."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import prp3
from prp3 import _core

# One process per call: the memory cache must not hide what the disk holds.
_PROBE = """
import json, sys, numpy as np, prp3
fis = prp3.paper.fis(sys.argv[1])
core, source = fis._core_fis.surface(int(sys.argv[2]), int(sys.argv[2]), "bilinear", sys.argv[3] == "1")
again, second = fis._core_fis.surface(int(sys.argv[2]), int(sys.argv[2]), "bilinear", False)
print(json.dumps({"source": source, "second": second, "values": list(core.values), "err": list(core.max_error),
                  "dir": str(prp3.fuzzy.surface_cache_dir())}))
"""


def _probe(env: dict[str, str], variant: str = "printed", n: int = 41, measure: bool = False) -> dict[str, object]:
    full = {**os.environ, **env}
    for k in ("PRP3_CACHE_DIR", "PRP3_NO_CACHE"):
        if k not in env:
            full.pop(k, None)
    out = subprocess.run(
        [sys.executable, "-c", _PROBE, variant, str(n), "1" if measure else "0"],
        env=full,
        capture_output=True,
        text=True,
        check=True,
    )
    return dict(json.loads(out.stdout))


def test_a_second_process_reads_the_table_from_disk(tmp_path: Path) -> None:
    env = {"PRP3_CACHE_DIR": str(tmp_path)}
    first, second = _probe(env), _probe(env)
    assert (first["source"], first["second"]) == ("built", "memory")
    assert second["source"] == "disk"
    assert second["values"] == first["values"]
    uncached = prp3.paper.fis().surface(41, measure_error=False)
    np.testing.assert_array_equal(np.array(second["values"]), uncached.values.reshape(-1))
    assert second["dir"] == str(tmp_path)
    assert len(list(tmp_path.glob("surface-v*.bin"))) == 1


def test_a_measured_table_keeps_its_error_and_serves_an_unmeasured_request(tmp_path: Path) -> None:
    env = {"PRP3_CACHE_DIR": str(tmp_path)}
    measured = _probe(env, measure=True)
    err = np.array(measured["err"])
    assert np.all(np.isfinite(err)) and np.all(err > 0)
    plain = _probe(env)
    assert plain["source"] == "disk" and plain["values"] == measured["values"]
    assert np.isnan(prp3.paper.fis().surface(17, measure_error=False).max_error).all()


@pytest.mark.parametrize("damage", ["flip", "truncate", "empty", "foreign"])
def test_a_corrupt_or_foreign_file_is_rebuilt_not_trusted(tmp_path: Path, damage: str) -> None:
    env = {"PRP3_CACHE_DIR": str(tmp_path)}
    good = _probe(env)
    (entry,) = tmp_path.glob("surface-v*.bin")
    data = entry.read_bytes()
    if damage == "flip":
        bad = data[:1000] + bytes([data[1000] ^ 1]) + data[1001:]
    elif damage == "truncate":
        bad = data[: len(data) // 2]
    elif damage == "empty":
        bad = b""
    else:
        # A valid entry of another system, put where this one's should be.
        other = tmp_path / "other"
        _probe({"PRP3_CACHE_DIR": str(other)}, variant="corrected")
        bad = next(other.glob("surface-v*.bin")).read_bytes()
    entry.write_bytes(bad)
    again = _probe(env)
    assert again["source"] == "built"
    assert again["values"] == good["values"]
    assert entry.read_bytes() == data


def test_no_cache_writes_nothing(tmp_path: Path) -> None:
    got = _probe({"PRP3_CACHE_DIR": str(tmp_path), "PRP3_NO_CACHE": "1"})
    assert (got["source"], got["second"], got["dir"]) == ("built", "built", "None")
    assert not list(tmp_path.iterdir())


def test_the_default_directory_follows_xdg(tmp_path: Path) -> None:
    got = _probe({"XDG_CACHE_HOME": str(tmp_path)}, n=9)
    assert got["dir"] == str(tmp_path / "prp3")
    assert list((tmp_path / "prp3").glob("surface-v*.bin"))


def test_bad_arguments_name_the_parameter() -> None:
    fis = prp3.paper.fis()
    with pytest.raises(prp3.errors.InvalidParameterError, match="resolution"):
        fis.surface(1)
    with pytest.raises(prp3.errors.InvalidParameterError, match="resolution"):
        fis.surface(2.5)  # type: ignore[arg-type]
    with pytest.raises(prp3.errors.InvalidParameterError, match="measure_error"):
        fis.surface(9, measure_error="yes")  # type: ignore[arg-type]
    assert _core.surface_cache_dir() is not None
