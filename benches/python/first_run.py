"""A first run's time, cold and warm surface cache: ``Fis.surface()`` (with and without
its error survey: the latter is the paper servo's table) and the README's example, each in
a fresh process, so that only the disk cache carries over.

    python benches/python/first_run.py [--repeat 3]

Cold: an empty cache directory for each run. Warm: the directory the previous run filled.
Prints the median of the runs, s (process start and import included for the README).
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SURFACE = "import prp3, time; f = prp3.paper.fis(); t = time.perf_counter(); f.surface(measure_error={}); "
SURFACE += "print(time.perf_counter() - t)"


def readme_script() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    return "\n".join(re.findall(r"```python\n(.*?)```", text, flags=re.S))


def timed(code: str, cache: str, inner: bool) -> float:
    """Wall time of a fresh process running ``code`` (or the time it prints, ``inner``)."""
    env = dict(os.environ, PRP3_CACHE_DIR=cache, MPLBACKEND="Agg")
    env.pop("PRP3_NO_CACHE", None)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    return float(out.stdout.strip().splitlines()[-1]) if inner else wall


def cold_warm(code: str, repeat: int, inner: bool) -> tuple[float, float]:
    cold, warm = [], []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as cache:
            cold.append(timed(code, cache, inner))
            warm.append(timed(code, cache, inner))
    return statistics.median(cold), statistics.median(warm)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    n = ap.parse_args().repeat
    rows = [
        ("Fis.surface() (1101², error measured)", SURFACE.format("True"), True),
        ("Fis.surface(measure_error=False) (the servo's paper table)", SURFACE.format("False"), True),
        ("README example, whole process", readme_script(), False),
    ]
    print(f"{'what':<60} {'cold (s)':>9} {'warm (s)':>9}   median of {n}, {os.cpu_count()} cores")
    for name, code, inner in rows:
        cold, warm = cold_warm(code, n, inner)
        print(f"{name:<60} {cold:>9.3f} {warm:>9.3f}")


if __name__ == "__main__":
    main()
