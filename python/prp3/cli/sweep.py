"""``prp3 sweep``: a Monte Carlo robustness study. With no options it runs the default
study of the paper preset (every controller on the same perturbed robot, plant and path)
and writes ``results.csv``, ``failures.csv``, ``summary.json`` and the summary plots.

Rerunning the same command resumes from ``OUT/checkpoint`` (a different seed, study or
spread there is refused)."""

from __future__ import annotations

import argparse
import errno
import time
from contextlib import nullcontext
from pathlib import Path
from typing import Any

from .. import __version__, _json
from .._files import output_dir
from ..errors import Prp3Error
from ._options import plots, progress

#: A full disk, a quota, a file too large, a read-only or failing disk.
_WRITE_ERRORS = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EIO)


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "sweep",
        help="Monte Carlo robustness sweep (paired comparison of controllers)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--samples", type=int, default=None, help="number of samples")
    p.add_argument("--seed", type=int, default=None, help="seed (default 0)")
    p.add_argument(
        "--spread",
        action="append",
        default=[],
        metavar="SPEC",
        help="a perturbation: NAME=P%% | NAME=family(args) | NAME*=family(args) | "
        "NAME+=family(args); families uniform, normal, truncnormal, lognormal, choice "
        "(repeatable; replaces the default spreads)",
    )
    p.add_argument("--scenario", type=Path, default=None, help="a scenario file (TOML)")
    p.add_argument("--study", default=None, help="study: servo (default) or gate")
    p.add_argument("--controllers", default=None, help="comma-separated controllers")
    p.add_argument(
        "--option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a study option (servo: joints=1,3|3|1, rules=printed|corrected, "
        "input_scaling=multiply|divide, output_scaling=raw|normalised, "
        "allow_unstable=true|false, step_s=SECONDS); repeatable",
    )
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="Dask scheduler")
    p.add_argument("--threads", type=int, default=None, help="threads (default: all cores)")
    p.add_argument("--chunk-size", type=int, default=None, help="samples per chunk")
    p.add_argument("--out", type=Path, default=Path("prp3-out/sweep"), help="output folder")
    p.add_argument("--format", choices=["png", "svg"], default="png", help="figure format")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument(
        "--list-parameters",
        action="store_true",
        help="print the study's parameter names, units and nominal values, then exit",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar (there is none in pipes either)")
    p.set_defaults(run=run)


def _settings(args: argparse.Namespace) -> tuple[Any, list[Any], int, int]:
    from .. import sweep
    from . import UsageError

    settings: dict[str, Any] = {}
    if args.scenario is not None:
        study, spreads, settings = sweep.load_scenario(args.scenario)
    else:
        name = args.study or "servo"
        if name not in sweep.DEFAULT_CONTROLLERS:
            raise UsageError(f"--study = {name!r}: allowed {', '.join(sweep.DEFAULT_CONTROLLERS)}")
        study = sweep.default_study(name)
        spreads = [] if args.spread else sweep.default_spreads(name)
    if args.study is not None and args.scenario is not None and args.study != study.study:
        raise UsageError("--study conflicts with the scenario file's study")
    options = dict(study.options)
    for kv in args.option:
        key, sep, value = kv.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"--option {kv!r}: allowed KEY=VALUE")
        options[key.strip()] = value.strip()
    controllers = study.controllers
    if args.controllers:
        controllers = tuple(c.strip() for c in args.controllers.split(","))
    study = sweep.Study(study.study, controllers, study.nominal, options)
    extra = [sweep.parse_spread(s) for s in args.spread]
    names = {p.parameter for p in extra}
    spreads = [p for p in spreads if p.parameter not in names] + extra
    samples = args.samples if args.samples is not None else settings.get("samples")
    if samples is None:
        samples = sweep.defaults.DEFAULT_SAMPLES.get(study.study, 200)
    seed = args.seed if args.seed is not None else settings.get("seed", 0)
    if samples < 1:
        raise UsageError(f"--samples = {samples}: allowed 1 or more")
    if seed < 0 or seed >= 2**64:
        raise UsageError(f"--seed = {seed}: allowed 0 to 2**64 - 1")
    if args.threads is not None and args.threads < 1:
        raise UsageError(f"--threads = {args.threads}: allowed 1 or more")
    return study, spreads, int(samples), int(seed)


def run(args: argparse.Namespace) -> int:
    from .. import sweep
    from ..sweep.execute import check
    from . import interrupted_status

    study, spreads, samples, seed = _settings(args)
    if args.list_parameters:
        for p in study.parameters:
            print(f"{p.name:<28} {p.nominal!r:>14} {p.unit:<8} {p.description}")
        return 0
    # Everything is checked before --out is created: a refused run leaves nothing.
    out = output_dir("--out", args.out)
    check(
        study, spreads, samples, seed, threads=args.threads, chunk_size=args.chunk_size, checkpoint=out / "checkpoint"
    )
    draw = plots("sweep", args.no_plots)  # matplotlib imported up front, when drawing
    out.mkdir(parents=True, exist_ok=True)
    print(f"prp3 {__version__} sweep: study {study.study} {study.controllers}, {samples} samples, seed {seed}")
    for p in spreads:
        print(f"  {p}")
    ctx = sweep.dask_executor(args.scheduler) if args.scheduler else nullcontext(None)
    start = time.perf_counter()
    interrupted = False
    with ctx as executor:
        try:
            result = sweep.run(
                study,
                spreads,
                samples,
                seed,
                threads=args.threads,
                chunk_size=args.chunk_size,
                executor=executor,
                checkpoint=out / "checkpoint",
                progress=progress(args.quiet),
            )
        except sweep.SweepInterrupted as exc:
            result, interrupted = exc.result, True
        except (MemoryError, OSError) as exc:
            # Out of memory or disk: every finished chunk is already in the checkpoint.
            if isinstance(exc, OSError) and exc.errno not in _WRITE_ERRORS:
                raise
            why = "out of memory" if isinstance(exc, MemoryError) else "cannot write"
            raise Prp3Error(
                f"{why} ({' '.join(str(exc).split())}); the finished samples are saved in "
                f"{out / 'checkpoint'}: rerun the same command to resume"
            ) from exc
    elapsed = time.perf_counter() - start
    result.to_csv(out / "results.csv")
    result.failures_csv(out / "failures.csv")
    summary = result.summary()
    meta = {
        "prp3": result.version,
        "seed": seed,
        "samples": samples,
        "completed": len(result.samples),
        "study": study.to_dict(),
        "perturbations": [str(p) for p in spreads],
        "summary": summary.to_dict(),
        "elapsed_s": elapsed,
    }
    # NaN (a metric undefined over the samples) is null: strict readers refuse NaN.
    (out / "summary.json").write_text(_json.dumps(meta))
    written = ["results.csv", "failures.csv", "summary.json"]
    if draw and len(result.samples):
        for kind in ("distributions", "paired"):
            fig = result.plot(kind)
            fig.savefig(out / f"{kind}.{args.format}", dpi=110)
            written.append(f"{kind}.{args.format}")
    print(summary)
    print(f"wrote {', '.join(written)} to {out} ({elapsed:.3g} s)")
    if interrupted:
        print(
            f"interrupted: {len(result.samples)} of {samples} samples done and saved in "
            f"{out / 'checkpoint'}; rerun the same command to resume"
        )
        return interrupted_status()
    return 0
