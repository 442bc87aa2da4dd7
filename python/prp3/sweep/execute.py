"""Running a sweep: locally on all cores (the Rust core's rayon pool, GIL released), or
chunk by chunk on any :class:`concurrent.futures.Executor` (a process pool, a Dask
cluster's ``Client.get_executor()``), with checkpoints, progress and Ctrl-C.

Every sample's bits depend only on (study, perturbations, seed, sample index, prp3
version), so the result is the same for any thread count, chunk size or executor."""

from __future__ import annotations

import concurrent.futures as cf
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from .._arrays import _invalid, _what, integer
from .._files import output_dir
from ..errors import Prp3Error
from .checkpoint import Checkpoint, Chunk, describe
from .result import Failure, SweepResult
from .spec import Perturbation, Study, fingerprint

__all__ = ["SweepInterrupted", "run"]

Progress = Callable[[int, int], Any]


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep. ``result`` holds every sample completed before it (also
    saved in the checkpoint, when there is one, so rerunning resumes)."""

    def __init__(self, result: SweepResult) -> None:
        super().__init__(f"sweep interrupted after {len(result.samples)} of {result.requested} samples")
        self.result = result


def _evaluate(study_args: Any, perturbation_args: Any, seed: int, samples: list[int], threads: int) -> Chunk:
    """One chunk, in whatever process runs it (module-level so executors can pickle it)."""
    s, drawn, metrics, failures, _ = _core.sweep_run(study_args, perturbation_args, seed, samples, threads)
    return s, drawn, metrics, failures


def check(
    study: Study,
    perturbations: Iterable[Perturbation],
    samples: int,
    seed: int,
    *,
    threads: int | None = None,
    chunk_size: int | None = None,
    checkpoint: str | Path | None = None,
) -> tuple[int, int, tuple[Perturbation, ...], int | None, int | None, Path | None]:
    """Every argument of :func:`run` checked, before any work or file (the CLI calls it
    before it creates ``--out``).

    Returns
    -------
    tuple
        (samples, seed, perturbations, threads, chunk_size, checkpoint folder), validated.

    Raises
    ------
    InvalidParameterError
        Naming the argument (or the perturbation's parameter) and what is allowed.
    """
    if not isinstance(study, Study):
        raise _invalid("study", _what(study), "a prp3.sweep.Study")
    if isinstance(perturbations, (str, Perturbation)) or not isinstance(perturbations, Iterable):
        raise _invalid("perturbations", _what(perturbations), "a sequence of prp3.sweep.Perturbation")
    perturbations = tuple(perturbations)
    for i, p in enumerate(perturbations):
        if not isinstance(p, Perturbation):
            raise _invalid(f"perturbations[{i}]", _what(p), "a Perturbation (see prp3.sweep.parse_spread)")
    total = integer("samples", samples, 1, int(_core.MAX_SWEEP_SAMPLES))
    seed = integer("seed", seed, 0, 2**64 - 1)
    if threads is not None:
        threads = integer("threads", threads, 1, 1024)
    if chunk_size is not None:
        chunk_size = integer("chunk_size", chunk_size, 1, total)
    folder = None if checkpoint is None else output_dir("checkpoint", checkpoint)
    # The core checks names, distributions and the study on an empty run.
    _core.sweep_run(study._core_args(), [p._core_args() for p in perturbations], seed, [], 1)
    return total, seed, perturbations, threads, chunk_size, folder


def run(
    study: Study,
    perturbations: Iterable[Perturbation] = (),
    samples: int = 1000,
    seed: int = 0,
    *,
    threads: int | None = None,
    chunk_size: int | None = None,
    executor: cf.Executor | None = None,
    checkpoint: str | Path | None = None,
    progress: bool | Progress = True,
    retries: int = 3,
) -> SweepResult:
    """Run a Monte Carlo sweep: ``samples`` perturbed scenarios, every controller of
    ``study`` on each (a paired comparison).

    Parameters
    ----------
    study : Study
        What runs on each sample.
    perturbations : iterable of Perturbation
        What varies (parameter names from ``study.parameters``; see
        :func:`prp3.sweep.parse_spread`). Sample i's values depend only on (seed, i).
    samples : int
        Number of samples, 1 to ``MAX_SWEEP_SAMPLES``; indices 0 … samples − 1.
    seed : int
        Seed in [0, 2⁶⁴).
    threads : int, optional
        Threads per evaluation: locally all cores by default; 1 per task with an executor.
    chunk_size : int, optional
        Samples per call (per task with an executor; per checkpoint file). Defaults: 256
        locally, ``ceil(samples / 64)`` with an executor. The result does not depend on it.
    executor : concurrent.futures.Executor, optional
        Runs the chunks (a ``ProcessPoolExecutor`` with the ``spawn`` start method, or
        Dask's ``Client.get_executor()``). A chunk whose task fails for a reason other
        than prp3's own (a lost worker, a broken connection) is resubmitted up to
        ``retries`` times.
    checkpoint : path, optional
        A folder: completed chunks are saved as they arrive, and a rerun with the same
        arguments skips them. A corrupt folder, one of another sweep, or one whose first
        sample this build no longer reproduces bit for bit (the model changed), is refused.
    progress : bool or callable, default True
        True for a tqdm bar, shown on a terminal only (never in pipes or logs); False
        for none; a callable gets (done, total).

    Returns
    -------
    SweepResult
        Ordered by sample index. A failed sample (invalid drawn parameter, divergence,
        unreachable pose) is a :class:`Failure` record, not an exception.

    Raises
    ------
    SweepInterrupted
        On Ctrl-C, carrying the samples completed so far.
    """
    args = check(study, perturbations, samples, seed, threads=threads, chunk_size=chunk_size, checkpoint=checkpoint)
    total, seed, perturbations, threads, chunk_size, folder = args
    retries = integer("retries", retries, 0, 100)
    study_args = study._core_args()
    pert_args = [p._core_args() for p in perturbations]
    _, controllers, metric_names = study.describe()

    store = None
    chunks: list[Chunk] = []
    if folder is not None:
        store = Checkpoint(
            folder,
            fingerprint(study, perturbations, seed),
            describe(study, perturbations, seed),
        )
        stored = list(store.chunks())
        first = next((c for c in stored if len(c[0])), None)
        if first is not None:
            # The same model wrote the folder? One sample again, bit for bit (see checkpoint).
            store.verify(first, _evaluate(study_args, pert_args, seed, [int(first[0][0])], 1))
        for c in stored:
            keep = c[0] < total
            chunks.append((c[0][keep], c[1][keep], c[2][keep], [f for f in c[3] if f[0] < total]))
    done = np.zeros(total, dtype=bool)
    for c in chunks:
        done[c[0].astype(np.int64)] = True
    todo = np.flatnonzero(~done).tolist()

    bar = _progress_bar(progress, total, int(done.sum()))

    def finish() -> SweepResult:
        return _assemble(study, perturbations, seed, chunks, controllers, metric_names, total)

    try:
        if executor is None:
            size = chunk_size or 256
            parts = [todo[k : k + size] for k in range(0, len(todo), size)]
            if _run_here(parts, study_args, pert_args, seed, threads or 0, chunks, store, bar):
                raise SweepInterrupted(finish())
        else:
            size = chunk_size or max(1, -(-total // 64))
            parts = [todo[k : k + size] for k in range(0, len(todo), size)]
            _run_on(executor, parts, study_args, pert_args, seed, threads or 1, retries, chunks, store, bar)
    except SweepInterrupted:
        raise
    except KeyboardInterrupt:
        raise SweepInterrupted(finish()) from None
    finally:
        bar.close()
    return finish()


def _run_here(
    parts: Sequence[list[int]],
    study_args: Any,
    pert_args: Any,
    seed: int,
    threads: int,
    chunks: list[Chunk],
    store: Checkpoint | None,
    bar: _Bar,
) -> bool:
    """Evaluate ``parts`` in this process, each saved as it completes; True when a
    Ctrl-C stopped one (its completed samples are kept)."""
    for part in parts:
        base = bar.done
        s, drawn, metrics, failures, interrupted = _core.sweep_run(
            study_args,
            pert_args,
            seed,
            part,
            threads,
            (lambda d, base=base: bar.set(base + d)) if bar.active else None,
        )
        chunk = (s, drawn, metrics, failures)
        chunks.append(chunk)
        if store is not None:
            store.save(chunk)
        bar.set(base + len(s))
        if interrupted:
            return True
    return False


def _run_on(
    executor: cf.Executor,
    parts: Sequence[list[int]],
    study_args: Any,
    pert_args: Any,
    seed: int,
    threads: int,
    retries: int,
    chunks: list[Chunk],
    store: Checkpoint | None,
    bar: _Bar,
) -> None:
    def submit(part: list[int]) -> cf.Future[Chunk]:
        return executor.submit(_evaluate, study_args, pert_args, seed, part, threads)

    pending = {submit(p): (p, 0) for p in parts}
    try:
        while pending:
            finished, _ = cf.wait(list(pending), return_when=cf.FIRST_COMPLETED)
            for fut in finished:
                part, tries = pending.pop(fut)
                try:
                    chunk = fut.result()
                except (Prp3Error, ValueError, TypeError):
                    raise
                except Exception as exc:
                    # A lost worker or connection: the chunk's bits do not depend on where
                    # it runs, so running it again elsewhere is safe.
                    if tries >= retries:
                        raise Prp3Error(
                            f"sweep chunk of samples {part[0]}-{part[-1]} failed {tries + 1} times; last error: {exc!r}"
                        ) from exc
                    pending[submit(part)] = (part, tries + 1)
                    continue
                chunks.append(chunk)
                if store is not None:
                    store.save(chunk)
                bar.set(bar.done + len(chunk[0]))
    finally:
        for fut in pending:
            fut.cancel()


def _assemble(
    study: Study,
    perturbations: tuple[Perturbation, ...],
    seed: int,
    chunks: list[Chunk],
    controllers: list[str],
    metric_names: list[str],
    total: int,
) -> SweepResult:
    p, c, m = len(perturbations), len(controllers), len(metric_names)
    live = [ch for ch in chunks if len(ch[0])]
    if live:
        samples = np.concatenate([ch[0] for ch in live]).astype(np.int64)
        drawn = np.concatenate([ch[1].reshape(len(ch[0]), p) for ch in live])
        metrics = np.concatenate([ch[2].reshape(len(ch[0]), c * m) for ch in live])
    else:
        samples = np.zeros(0, dtype=np.int64)
        drawn = np.zeros((0, p))
        metrics = np.zeros((0, c * m))
    order = np.argsort(samples, kind="stable")
    samples, drawn, metrics = samples[order], drawn[order], metrics[order]
    if np.any(np.diff(samples) <= 0):
        raise Prp3Error("internal error: a sample was evaluated twice")
    failures = sorted((int(s), int(k), str(kind), str(msg)) for ch in live for (s, k, kind, msg) in ch[3])
    return SweepResult(
        study=study,
        perturbations=perturbations,
        seed=seed,
        version=_core.__version__,
        samples=samples,
        parameters=tuple(q.parameter for q in perturbations),
        drawn=np.ascontiguousarray(drawn),
        controllers=tuple(controllers),
        metric_names=tuple(metric_names),
        metrics=np.ascontiguousarray(metrics.reshape(len(samples), c, m)),
        failures=tuple(Failure(s, controllers[k], kind, msg) for s, k, kind, msg in failures),
        requested=total,
    )


class _Bar:
    """Progress as (done, total): a tqdm bar, a user callback, or nothing."""

    def __init__(self, total: int, done: int, tqdm_bar: Any = None, callback: Any = None):
        self.total, self.done = total, done
        self._bar, self._cb = tqdm_bar, callback
        self.active = tqdm_bar is not None or callback is not None

    def set(self, done: int) -> bool:
        if done != self.done:
            if self._bar is not None:
                self._bar.update(done - self.done)
            self.done = done
            if self._cb is not None:
                self._cb(done, self.total)
        return True

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _progress_bar(progress: bool | Progress, total: int, done: int) -> _Bar:
    if callable(progress):
        return _Bar(total, done, callback=progress)
    if progress:
        try:
            from tqdm.auto import tqdm
        except ImportError:
            return _Bar(total, done)
        # disable=None: a bar on a terminal only, never in pipes or logs.
        return _Bar(total, done, tqdm_bar=tqdm(total=total, initial=done, unit="sample", disable=None))
    return _Bar(total, done)
