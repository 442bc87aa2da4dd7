"""``prp3 fuzzy``: read, evaluate, convert and plot fuzzy systems in MATLAB ``.fis``, FCL
(IEC 61131-7, jFuzzyLogic, fuzzylite) and fuzzylite FLL files.

- ``prp3 fuzzy info FILE``: variables, sets, rules and methods;
- ``prp3 fuzzy eval FILE (--input CSV | --grid N)``: outputs as CSV (stdout or ``--out``);
- ``prp3 fuzzy convert IN OUT``: the format of each by its extension;
- ``prp3 fuzzy plot FILE --out DIR``: membership functions, and the output surface of a
  two-input system.
"""

from __future__ import annotations

import argparse
import csv
import io
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from ..errors import InvalidParameterError, ParseError
from ..fuzzy import Fis, load


def add_parser(sub: Any) -> None:
    p = sub.add_parser("fuzzy", help="read, evaluate, convert and plot .fis, .fcl and .fll fuzzy systems")
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    def common(q: argparse.ArgumentParser) -> None:
        q.add_argument("file", type=Path, help="a .fis, .fcl or .fll file")
        q.add_argument(
            "--dialect",
            choices=["auto", "iec", "jfuzzylogic", "fuzzylite"],
            default="auto",
            help="FCL dialect (default: read from the file)",
        )

    info = actions.add_parser("info", help="variables, sets, rules and methods")
    common(info)
    ev = actions.add_parser("eval", help="evaluate on a CSV of inputs or a grid; CSV out")
    common(ev)
    src = ev.add_mutually_exclusive_group(required=True)
    src.add_argument("--input", type=Path, help="CSV of inputs, one column per input (a header row is optional)")
    src.add_argument("--grid", type=int, help="N points per input over its range (N^inputs rows)")
    ev.add_argument("--out", type=Path, help="output CSV (default: stdout)")
    ev.add_argument("--resolution", default=None, help='"exact" or a number of output points')
    ev.add_argument("--sampling", choices=["points", "midpoint"], default=None, help="MATLAB's or fuzzylite's")
    conv = actions.add_parser("convert", help="write IN in the format of OUT's extension")
    common(conv)
    conv.add_argument("out", type=Path, help="a .fis, .fcl or .fll file to write")
    pl = actions.add_parser("plot", help="membership functions (and the surface of a 2-input system)")
    common(pl)
    pl.add_argument("--out", type=Path, required=True, help="output folder")
    pl.add_argument("--format", choices=["png", "svg"], default="png", help="figure format")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from . import UsageError

    try:
        fis = load(args.file, dialect=args.dialect)
    except ParseError as exc:
        raise UsageError(str(exc)) from None
    except OSError as exc:
        raise UsageError(f"{args.file}: {exc.strerror or exc}") from None
    if args.action == "info":
        print(describe(fis))
        return 0
    if args.action == "convert":
        return _convert(fis, args.out, UsageError)
    if args.action == "eval":
        return _eval(fis, args, UsageError)
    return _plot(fis, args, UsageError)


def describe(fis: Fis) -> str:
    """The text ``prp3 fuzzy info`` prints."""
    m = fis.methods
    lines = [
        f"{fis.name}: {fis.kind}, {len(fis.inputs)} inputs, {len(fis.outputs)} outputs, {len(fis.rules)} rules",
        f"methods: and {m['and_method']}, or {m['or_method']}, implication {m['implication']}, "
        f"aggregation {m['aggregation']}, defuzzification {m['defuzz']}",
        f"resolution {fis.resolution}"
        + (f" ({fis.sampling})" if fis.resolution != "exact" else "")
        + f", inputs out of range: {fis.out_of_range}",
    ]
    for what, vs in (("input", fis.inputs), ("output", fis.outputs)):
        for j, v in enumerate(vs):
            extra = f", no rule fired: {fis.no_rule_fired[j]}" if what == "output" else ""
            lines.append(f"{what} {v.name} [{v.range[0]:g}, {v.range[1]:g}]{extra}")
            for s in v.sets:
                lines.append(f"  {s.name}: {s.type} [{' '.join(f'{p:g}' for p in s.params)}]")
    lines.append("rules:")
    for n, (ant, con, w, conj) in enumerate(fis.rules, 1):
        conds = [
            f"{v.name} is {'not ' if a < 0 else ''}{v.sets[abs(a) - 1].name}" for v, a in zip(fis.inputs, ant) if a != 0
        ]
        outs = [f"{v.name} is {v.sets[c - 1].name}" for v, c in zip(fis.outputs, con) if c > 0]
        weight = f" with {w:g}" if w != 1.0 else ""
        lines.append(f"  {n}: if {(' and ' if conj else ' or ').join(conds)} then {' and '.join(outs)}{weight}")
    return "\n".join(lines)


def _convert(fis: Fis, out: Path, usage: type[Exception]) -> int:
    if out.suffix.lower() not in (".fis", ".fcl", ".fll"):
        raise usage(f"{out}: the output's extension must be .fis, .fcl or .fll")
    if out.is_dir():
        raise usage(f"{out}: is a folder")
    try:
        fis.save(out)
    except OSError as exc:
        raise usage(f"{out}: {exc.strerror or exc}") from None
    print(f"wrote {out}")
    return 0


def _inputs(fis: Fis, args: argparse.Namespace, usage: type[Exception]) -> np.ndarray:
    n_in = len(fis.inputs)
    if args.grid is not None:
        if args.grid < 1 or float(args.grid) ** n_in > _core.MAX_SAMPLES:
            raise usage(f"--grid {args.grid}: allowed 1 to {int(_core.MAX_SAMPLES ** (1 / n_in))} for {n_in} inputs")
        axes = [np.linspace(v.range[0], v.range[1], args.grid) for v in fis.inputs]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.column_stack([m.ravel() for m in mesh])
    try:
        text = args.input.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise usage(f"--input {args.input}: {getattr(exc, 'strerror', None) or exc}") from None
    rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    if rows and not _numeric(rows[0]):
        rows = rows[1:]
    data = []
    for k, r in enumerate(rows, 1):
        if len(r) != n_in or not _numeric(r):
            raise usage(f"--input {args.input}: row {k} has {len(r)} fields, {n_in} numbers expected")
        data.append([float(c) for c in r])
    return np.array(data, dtype=float).reshape(-1, n_in)


def _numeric(row: list[str]) -> bool:
    try:
        [float(c) for c in row]
    except ValueError:
        return False
    return True


def _eval(fis: Fis, args: argparse.Namespace, usage: type[Exception]) -> int:
    x = _inputs(fis, args, usage)
    if args.resolution is not None or args.sampling is not None:
        text: str | None = args.resolution
        res: str | int | None = text
        if text is not None and text != "exact":
            if not text.isdigit():
                raise usage(f'--resolution {text}: allowed "exact" or a number of points')
            res = int(text)
        try:
            fis = fis.with_options(resolution=res, sampling=args.sampling)
        except InvalidParameterError as exc:
            raise usage(f"--resolution: {exc}") from None
    y = fis.evaluate(x) if len(x) else np.zeros((0, len(fis.outputs)))
    header = ",".join([v.name for v in fis.inputs] + [v.name for v in fis.outputs])
    table = np.column_stack([x, y]) if len(x) else np.zeros((0, x.shape[1] + y.shape[1]))
    if args.out is not None:
        try:
            np.savetxt(args.out, table, delimiter=",", header=header, comments="", fmt="%.17g")
        except OSError as exc:
            raise usage(f"--out {args.out}: {exc.strerror or exc}") from None
        print(f"wrote {len(table)} rows to {args.out}", file=sys.stderr)
    else:
        try:
            np.savetxt(sys.stdout, table, delimiter=",", header=header, comments="", fmt="%.17g")
            sys.stdout.flush()
        except BrokenPipeError:
            # The reader stopped early (`| head`): not an error; keep Python's exit quiet.
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


def _plot(fis: Fis, args: argparse.Namespace, usage: type[Exception]) -> int:
    from ..plot import require_matplotlib

    require_matplotlib()
    from ..plot.fuzzy import membership_figure, surface_figure

    out: Path = args.out
    if out.exists() and not out.is_dir():
        raise usage(f"--out {out}: exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise usage(f"--out {out}: {exc.strerror or exc}") from None
    written = [f"membership.{args.format}"]
    membership_figure(fis, title=f"{fis.name}: membership functions").savefig(out / written[0], dpi=120)
    if len(fis.inputs) == 2:
        written.append(f"surface.{args.format}")
        surface_figure(fis, title=f"{fis.name}: output surfaces").savefig(out / written[1], dpi=120)
    print(f"wrote {', '.join(written)} to {out}")
    return 0
