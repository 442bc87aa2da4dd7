"""Sweep results: the table ordered by sample index, failures as records, the paired
summary, and CSV that reads back bit-exact."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .._arrays import FloatArray, _invalid, text, vector
from .._files import output_file, read_text
from ..errors import ParseError
from .spec import Perturbation, Study

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Failure", "PairedStats", "Summary", "SweepResult", "read_csv"]


@dataclass(frozen=True)
class Failure:
    """One failed controller run: ``sample`` index, ``controller`` name, ``kind``
    (``"invalid-parameter"``, ``"unreachable"``, ``"unstable"``, ``"diverged"``,
    ``"error"``) and the error's ``message``."""

    sample: int
    controller: str
    kind: str
    message: str


@dataclass(frozen=True)
class SweepResult:
    """The completed samples of a sweep, ordered by sample index.

    Attributes
    ----------
    study, perturbations, seed
        What was run (with :attr:`version`, the prp3 version, they decide every bit).
    samples : ndarray of int64, shape (n,)
        Sample indices, increasing.
    parameters : tuple of str
        Names of the drawn parameters (columns of ``drawn``).
    drawn : ndarray, shape (n, p)
        The value each sample used, in the parameter's registry unit.
    controllers, metric_names : tuple of str
        Axes 1 and 2 of ``metrics``.
    metrics : ndarray, shape (n, c, m)
        Metric values (units in the names); NaN where that run failed.
    failures : tuple of Failure
        Every failed run, by sample then controller.
    requested : int
        Samples the sweep asked for (``len(samples) < requested`` after an interrupt).
    """

    study: Study
    perturbations: tuple[Perturbation, ...]
    seed: int
    version: str
    samples: NDArray[np.int64]
    parameters: tuple[str, ...]
    drawn: FloatArray
    controllers: tuple[str, ...]
    metric_names: tuple[str, ...]
    metrics: FloatArray
    failures: tuple[Failure, ...] = field(default=())
    requested: int = 0

    @property
    def complete(self) -> bool:
        """True when every requested sample is present."""
        return len(self.samples) == self.requested

    def metric(self, controller: str, name: str) -> FloatArray:
        """One metric of one controller over the samples (NaN where it failed)."""
        c = _index(self.controllers, controller, "controller")
        m = _index(self.metric_names, name, "metric")
        return self.metrics[:, c, m]

    def failed(self, controller: str | None = None) -> NDArray[np.bool_]:
        """Mask of samples whose run of ``controller`` (any controller if None) failed."""
        if controller is not None:
            _index(self.controllers, text("controller", controller), "controller")
        bad = {f.sample for f in self.failures if controller is None or f.controller == controller}
        return np.isin(self.samples, np.fromiter(bad, dtype=np.int64, count=len(bad)))

    def summary(self, baseline: str | None = None, contender: str | None = None) -> Summary:
        """Paired comparison of ``contender`` against ``baseline`` (default: the last
        controller against the first) on every metric, over the samples where both ran."""
        baseline = self.controllers[0] if baseline is None else text("baseline", baseline)
        contender = self.controllers[-1] if contender is None else text("contender", contender)
        stats = {}
        for name in self.metric_names:
            b, c = self.metric(baseline, name), self.metric(contender, name)
            stats[name] = PairedStats.of(b, c)
        per = {ctl: {name: _describe(self.metric(ctl, name)) for name in self.metric_names} for ctl in self.controllers}
        return Summary(
            baseline=baseline,
            contender=contender,
            samples=len(self.samples),
            requested=self.requested,
            paired=stats,
            per_controller=per,
            failures=self.failures,
        )

    def __repr__(self) -> str:
        return (
            f"SweepResult(study {self.study.study!r}, {len(self.samples)} of {self.requested} samples, "
            f"seed {self.seed}, controllers {list(self.controllers)}, {len(self.metric_names)} metrics, "
            f"{len(self.failures)} failed runs)"
        )

    def to_dict(self) -> dict[str, Any]:
        """The table of :meth:`to_csv` as columns of equal length (``pandas.DataFrame``
        takes it): ``sample``, the drawn parameters, then ``controller.metric``."""
        n = len(self.samples)
        flat = self.metrics.reshape(n, -1)
        names = self.columns()
        cols: dict[str, Any] = {"sample": self.samples}
        cols.update({p: self.drawn[:, i] for i, p in enumerate(self.parameters)})
        cols.update({name: flat[:, j] for j, name in enumerate(names[1 + len(self.parameters) :])})
        return cols

    def metadata(self) -> dict[str, Any]:
        """What was run, as plain data: study, perturbations, seed, version, failures."""
        return {
            "study": self.study.to_dict(),
            "perturbations": [p.to_dict() for p in self.perturbations],
            "seed": self.seed,
            "version": self.version,
            "requested": self.requested,
            "failures": [f.__dict__.copy() for f in self.failures],
        }

    def to_pandas(self) -> Any:
        """:meth:`to_dict` as a ``pandas.DataFrame`` indexed by ``sample``;
        :meth:`metadata` in ``attrs``. Needs pandas."""
        from .._interop import frame

        return frame("SweepResult", self.to_dict(), "sample", self.metadata())

    def columns(self) -> list[str]:
        """CSV column names: ``sample``, the drawn parameters, ``controller.metric``."""
        return ["sample"] + list(self.parameters) + [f"{c}.{m}" for c in self.controllers for m in self.metric_names]

    def to_csv(self, path: str | Path) -> Path:
        """Write ``results.csv``-style rows; floats as ``repr`` (shortest round-trip, so
        ``float(text)`` gives back the same bits); NaN for a failed run. Failures go to
        :meth:`failures_csv`."""
        p = output_file("path", path)
        n = len(self.samples)
        flat = self.metrics.reshape(n, len(self.controllers) * len(self.metric_names))  # n may be 0
        with p.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(self.columns())
            for k in range(n):
                w.writerow(
                    [str(int(self.samples[k]))]
                    + [repr(float(x)) for x in self.drawn[k]]
                    + [repr(float(x)) for x in flat[k]]
                )
        return p

    def failures_csv(self, path: str | Path) -> Path:
        """Write the failures (sample, controller, kind, message)."""
        p = output_file("path", path)
        with p.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["sample", "controller", "kind", "message"])
            for f in self.failures:
                w.writerow([f.sample, f.controller, f.kind, f.message])
        return p

    def plot(self, kind: str = "distributions", ax: Any = None) -> Figure:
        """``kind="distributions"`` (each metric per controller) or ``"paired"`` (the
        paired differences). Needs matplotlib."""
        from ..plot import sweep as _plot

        if kind == "distributions":
            return _plot.distributions_figure(self, axes=ax)
        if kind == "paired":
            return _plot.paired_figure(self, axes=ax)
        raise _invalid("kind", repr(kind), "'distributions' or 'paired'")


def read_csv(path: str | Path) -> tuple[list[str], NDArray[np.int64], FloatArray]:
    """Read a ``results.csv``.

    Parameters
    ----------
    path : str or path-like
        A file written by :meth:`SweepResult.to_csv`.

    Returns
    -------
    tuple
        (columns, sample indices (n,), values (n, columns − 1)).

    Raises
    ------
    ParseError
        A file that is not such a table, with the line and what is wrong there.
    """
    p, body = read_text("path", path, limit=MAX_CSV_BYTES)
    rows = list(csv.reader(io.StringIO(body, newline="")))
    if not rows or not rows[0] or rows[0][0] != "sample":
        raise _parse_error(p, 1, "expected the header row 'sample,...'")
    header = rows[0]
    samples, values = [], []
    for line, r in enumerate(rows[1:], start=2):
        if len(r) != len(header):
            raise _parse_error(p, line, f"{len(r)} fields, the header has {len(header)}")
        try:
            samples.append(int(r[0]))
            values.append([float(x) for x in r[1:]])
        except ValueError as exc:
            raise _parse_error(p, line, f"not a number ({exc})") from None
        if not 0 <= samples[-1] < 2**63:
            raise _parse_error(p, line, f"sample index {r[0]} out of [0, 2**63)")
    table = np.array(values, dtype=np.float64).reshape(len(values), len(header) - 1)
    return header, np.array(samples, dtype=np.int64), table


#: The largest results.csv :func:`read_csv` reads (a sweep of 10⁶ samples fits), bytes.
MAX_CSV_BYTES = 1 << 30


def _parse_error(path: Path, line: int, why: str) -> ParseError:
    err = ParseError(f"{path}: line {line}: {why}")
    err.line = line
    return err


def _index(names: tuple[str, ...], name: str, what: str) -> int:
    try:
        return names.index(name)
    except ValueError:
        raise _invalid(what, repr(name), ", ".join(names)) from None


def _describe(x: FloatArray) -> dict[str, float]:
    ok = x[np.isfinite(x)]
    if ok.size == 0:
        return {"n": 0.0, "mean": math.nan, "median": math.nan, "p5": math.nan, "p95": math.nan}
    return {
        "n": float(ok.size),
        "mean": float(np.mean(ok)),
        "median": float(np.median(ok)),
        "p5": float(np.percentile(ok, 5)),
        "p95": float(np.percentile(ok, 95)),
    }


@dataclass(frozen=True)
class PairedStats:
    """Paired differences d = contender − baseline of one metric over the samples where
    both runs succeeded: ``n``, ``mean``, ``median``, ``p5``, ``p95`` of d (the metric's
    unit), and ``win_rate``: the fraction of those samples where the contender's |value|
    is smaller (every metric of prp3's studies is better when smaller in magnitude: errors,
    lags, times, peaks), ties counted half."""

    n: int
    mean: float
    median: float
    p5: float
    p95: float
    win_rate: float

    @classmethod
    def of(cls, baseline: FloatArray, contender: FloatArray) -> PairedStats:
        """Paired statistics of ``contender`` against ``baseline``, two (n,) arrays of one
        metric over the same samples (NaN where a run failed: those pairs are left out)."""
        baseline, _ = vector("baseline", baseline)
        contender, _ = vector("contender", contender)
        if baseline.shape != contender.shape:
            raise _invalid("contender", f"{contender.size} values", f"one per baseline value ({baseline.size})")
        ok = np.isfinite(baseline) & np.isfinite(contender)
        b, c = baseline[ok], contender[ok]
        if b.size == 0:
            return cls(0, math.nan, math.nan, math.nan, math.nan, math.nan)
        d = c - b
        wins = np.count_nonzero(np.abs(c) < np.abs(b)) + 0.5 * np.count_nonzero(np.abs(c) == np.abs(b))
        return cls(
            int(b.size),
            float(np.mean(d)),
            float(np.median(d)),
            float(np.percentile(d, 5)),
            float(np.percentile(d, 95)),
            float(wins / b.size),
        )


@dataclass(frozen=True)
class Summary:
    """The paired comparison of a sweep (see :meth:`SweepResult.summary`)."""

    baseline: str
    contender: str
    samples: int
    requested: int
    paired: dict[str, PairedStats]
    per_controller: dict[str, dict[str, dict[str, float]]]
    failures: tuple[Failure, ...]

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-able)."""
        return {
            "baseline": self.baseline,
            "contender": self.contender,
            "samples": self.samples,
            "requested": self.requested,
            "paired": {k: v.__dict__.copy() for k, v in self.paired.items()},
            "per_controller": self.per_controller,
            "failures": [f.__dict__.copy() for f in self.failures],
        }

    def __str__(self) -> str:
        lines = [
            f"{self.samples} of {self.requested} samples; {self.contender} − {self.baseline} "
            "(paired differences; win = smaller magnitude)",
            f"{'metric':<24}{'n':>6}{'mean':>13}{'median':>13}{'p5':>13}{'p95':>13}{'win':>7}",
        ]
        if all(s.n == 0 for s in self.paired.values()):
            lines.append("  (no sample where both controllers ran: no paired statistics)")
        for name, s in self.paired.items():
            if s.n == 0:
                continue
            lines.append(
                f"{name:<24}{s.n:>6}{s.mean:>13.5g}{s.median:>13.5g}{s.p5:>13.5g}{s.p95:>13.5g}{s.win_rate:>7.1%}"
            )
        if self.failures:
            counts: dict[tuple[str, str], int] = {}
            for f in self.failures:
                counts[(f.controller, f.kind)] = counts.get((f.controller, f.kind), 0) + 1
            tally = ", ".join(f"{c} {k}: {n}" for (c, k), n in sorted(counts.items()))
            lines.append(f"{len(self.failures)} failed runs ({tally}):")
            for f in self.failures[:10]:
                lines.append(f"  sample {f.sample} {f.controller}: {f.kind}: {f.message}")
            if len(self.failures) > 10:
                lines.append(f"  ... and {len(self.failures) - 10} more (failures.csv)")
        else:
            lines.append("no failed runs")
        return "\n".join(lines)
