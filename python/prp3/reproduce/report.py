"""Turn a study's outcomes into the report (Markdown, HTML), ``metrics.json`` and figures."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__, paper
from ..paper.results import LAG_FRACTIONS_PCT, RESULTS, PaperNumber
from ..paper.results import as_dict as paper_dict
from .document import Document, Section, Table, fmt, footnoted, html_page, markdown
from .environment import footer_lines
from .study import READINGS, Outcome, Run, build_cascade
from .tables import write_csvs, write_readings
from .tuning import section as tuning_section
from .verdict import RULE, ratio, verdict

#: The servo metrics copied into metrics.json for every run (all the Rust core returns).
HEADLINE = ("mean_error_deg", "lag_s", "adjustment_time_s", "settling_time_s", "rms_error_deg")

_LABEL = {
    "adjustment_time_s": "adjustment time (s)",
    "lag_s": "lag (s)",
    "mean_error_deg": "mean tracking error (deg)",
    "improvement_pct": "improvement of |mean error| (%)",
}
_CTRL = {"pi": "PI", "fuzzy-pi": "fuzzy PI"}
#: Human headers, with units, for the HEADLINE metrics.
_HEADER = {
    "mean_error_deg": "mean error (deg)",
    "lag_s": "lag (s)",
    "adjustment_time_s": "adjustment time (s)",
    "settling_time_s": "settling time (s)",
    "rms_error_deg": "RMS error (deg)",
}
#: What each figure shows and what to look at in it.
CAPTIONS = {
    "fig3": "Fig. 3 — displacement, velocity and acceleration of the traverse S2 (3-4-5 quintic): "
    "velocity peaks at mid-move, acceleration is zero at both ends.",
    "fig4": "Fig. 4 — x, y, z of the platform against time: the lift, traverse and lower overlap, so "
    "z rises while x already moves.",
    "fig5": "Fig. 5 — path of the moving platform in the x–z plane: the gate shape with blended corners.",
    "fig6": "Fig. 6 — joint positions, velocities and accelerations: joints 1 and 2 coincide on this "
    "path (dashed and markers); joint 3 moves most.",
    "fig8": "Fig. 8 — membership functions of E, EC, ΔK_P and ΔK_I: seven Gaussians each, neighbours cross at 0.5.",
    "fig9": "Fig. 9 — output surfaces ΔK_P(E, EC) and ΔK_I(E, EC) of the fuzzy inference.",
    "fig12": "Fig. 12 — tracking of joint 3: the PI and fuzzy-PI curves lie on each other; the lower "
    "panel shows their difference (fuzzy PI − PI), orders of magnitude below the tracking error.",
    "fig13": "Fig. 13 — tracking of joint 1: as Fig. 12, the lower panel shows fuzzy PI − PI.",
    "fig14": "Fig. 14 — tracking error θ − r of each joint: the lag times the speed; the lower panel "
    "shows fuzzy PI − PI per joint.",
    "gains": "Fuzzy-PI gains K_P(t) and K_I(t), joint 3, each on its own axis: the band in mid-move is the "
    "≈ 97 kHz limit cycle; the zoom on the right resolves its swings.",
}


def _json_float(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _clean(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if hasattr(obj, "tolist"):
        return _clean(obj.tolist())
    return _json_float(obj)


def run_dict(run: Run) -> dict[str, Any]:
    d: dict[str, Any] = dict(run.metrics)
    if not run.ok:
        d = {"failed": run.failure, "failure_time_s": run.failure_time_s}
    return d


def ours(
    outcome: Outcome, number: PaperNumber, leg_map: dict[int, int] | None = None, error_sign: float = 1.0
) -> float:
    """prp3's value for one of the paper's numbers. The paper's "adjustment time" has no
    joint: prp3 reports the later of joints 3 and 1. ``leg_map`` renumbers the paper's
    joints; ``error_sign`` = −1 reads the error as desired − actual."""
    legs = [3, 1] if number.joint is None else [number.joint]
    if leg_map:
        legs = [leg_map[j] for j in legs]
    values = [outcome.metric(leg, number.controller, number.key) for leg in legs]
    if number.key == "mean_error_deg":
        values = [error_sign * v for v in values]
    return max(values) if all(math.isfinite(v) for v in values) else math.nan


#: Conventions the paper does not state, applied to prp3's runs without resimulating.
CONVENTIONS = (
    ("joint numbering swapped (paper's joint 3 = prp3's leg 1)", {3: 1, 1: 3}, 1.0),
    ("error read as desired − actual (r − θ)", {3: 3, 1: 1}, -1.0),
    ("both", {3: 1, 1: 3}, -1.0),
)


def implied_displacements(outcome: Outcome) -> list[list[str]]:
    """Mean error ≈ −lag · (q(T) − q(0)) / T for a loop that lags by a constant delay: the
    net joint displacement the paper's PI numbers imply, beside prp3's."""
    q = outcome.ref.joints.motor_angle
    duration = float(outcome.ref.joints.t[-1] - outcome.ref.joints.t[0])
    rows = []
    for joint in (3, 1):
        mean = next(n.value for n in RESULTS if (n.key, n.joint, n.controller) == ("mean_error_deg", joint, "pi"))
        lag = next(n.value for n in RESULTS if (n.key, n.joint, n.controller) == ("lag_s", joint, "pi"))
        implied = -mean * duration / lag
        net = float(q[-1, joint - 1] - q[0, joint - 1])
        ours_mean = outcome.metric(joint, "pi", "mean_error_deg")
        ours_lag = outcome.metric(joint, "pi", "lag_s")
        rows.append(
            [
                str(joint),
                fmt(implied),
                fmt(net),
                fmt(-ours_lag * net / duration),
                fmt(ours_mean),
            ]
        )
    return rows


def _reason(outcome: Outcome, number: PaperNumber, value: float) -> str:
    """The reason prp3 can show for a row, from its own runs."""
    legs = [3, 1] if number.joint is None else [number.joint]
    runs = [outcome.runs.get((leg, number.controller)) for leg in legs]
    if any(r is None or not r.ok for r in runs):
        bad = next(r for r in runs if r is None or not r.ok)
        return bad.failure if bad is not None and bad.failure else "not simulated"
    fuzzy = [outcome.runs.get((leg, "fuzzy-pi")) for leg in legs]
    pi = [outcome.runs.get((leg, "pi")) for leg in legs]
    if number.controller == "fuzzy-pi" and all(f and f.ok for f in fuzzy) and all(p and p.ok for p in pi):
        f, p = fuzzy[0], pi[0]
        assert f is not None and p is not None
        diff = f.metrics["mean_error_deg"] - p.metrics["mean_error_deg"]
        return (
            f"fuzzy gains stayed in K_P ∈ [{fmt(f.metrics.get('kp_min'))}, {fmt(f.metrics.get('kp_max'))}], "
            f"K_I ∈ [{fmt(f.metrics.get('ki_min'))}, {fmt(f.metrics.get('ki_max'))}]; the mean error differs from "
            f"the PI's by {fmt(diff, 3)} deg"
        )
    if number.key == "lag_s":
        return "the position loop's dominant pole (≈ −28 rad/s) sets a lag near 1/28 s ≈ 36 ms"
    if number.key == "adjustment_time_s":
        return "band = 2 % of the stroke; '—': the error never stays in it within the run"
    if number.key == "mean_error_deg":
        stroke = outcome.runs[(legs[0], number.controller)].metrics.get("stroke_deg", math.nan)
        return f"mean of θ − r over 0.3 s, stroke {fmt(stroke)} deg: mostly the lag times the speed"
    return ""


@dataclass
class Written:
    """Files written by :func:`write`, relative to the run folder."""

    files: list[str]


#: The paper's "adjustment time" read three ways (docs/readings.md §4): prp3 reports each.
ADJUSTMENT_READINGS = (
    ("adjustment_time_s", "reading 1: |error| enters the ±2 % band for good, from t = 0", None),
    ("onset_delay_s", "reading 2: how late the joint starts to move (onset delay)", None),
    ("settling_time_s", "reading 3: ±2 % settling after the move (reference held 0.2 s)", "settle"),
)


def _comparisons(outcome: Outcome, readings: dict[str, Outcome | str]) -> list[tuple[PaperNumber, str, float]]:
    """(paper number, label, prp3's value) for every row of the comparison table."""
    rows = []
    for n in RESULTS:
        if n.key != "adjustment_time_s":
            rows.append((n, _LABEL[n.key], ours(outcome, n)))
            continue
        for key, label, source in ADJUSTMENT_READINGS:
            src = outcome if source is None else readings.get(source)
            value = (
                ours(src, PaperNumber(key, n.joint, n.controller, n.value, n.unit, n.quote))
                if isinstance(src, Outcome)
                else math.nan
            )
            rows.append((n, f"adjustment time (s), {label}", value))
    return rows


def comparison_rows(outcome: Outcome, readings: dict[str, Outcome | str]) -> list[list[str]]:
    rows = []
    for n, label, v in _comparisons(outcome, readings):
        joint = "3 and 1 (later)" if n.joint is None else str(n.joint)
        rows.append(
            [
                label,
                joint,
                _CTRL[n.controller],
                fmt(n.value),
                fmt(v),
                fmt(ratio(v, n.value), 3),
                verdict(v, n.value),
                _reason(outcome, n, v),
            ]
        )
    return rows


def comparison_json(outcome: Outcome, readings: dict[str, Outcome | str]) -> list[dict[str, Any]]:
    return [
        {
            "key": n.key,
            "label": label,
            "joint": n.joint,
            "controller": n.controller,
            "paper": n.value,
            "prp3": v,
            "ratio": ratio(v, n.value),
            "verdict": verdict(v, n.value),
        }
        for n, label, v in _comparisons(outcome, readings)
    ]


def _reading_rows(key: str, title: str, result: Outcome | str, base: Outcome) -> list[list[str]]:
    if isinstance(result, str):
        return [[title, "—", "—", "—", "—", "—", result]]
    rows = []
    for ctrl in ("pi", "fuzzy-pi"):
        for leg in (3, 1):
            run = result.runs.get((leg, ctrl))
            if run is None:
                continue
            if not run.ok:
                rows.append([title, _CTRL[ctrl], str(leg), "—", "—", "—", run.failure or "failed"])
                continue
            m = run.metrics
            d_mean = m["mean_error_deg"] - base.metric(leg, ctrl, "mean_error_deg")
            note = f"Δ mean error vs preset {fmt(d_mean, 3)} deg"
            if ctrl == "fuzzy-pi" and "kp_swings" in m:
                # Which readings fall into the gains' limit cycle (counted at every update).
                note += f"; K_P swings {int(m['kp_swings'])}"
            rows.append(
                [
                    title,
                    _CTRL[ctrl],
                    str(leg),
                    fmt(m["mean_error_deg"]),
                    fmt(m["lag_s"]),
                    fmt(m.get("adjustment_time_s")),
                    note,
                ]
            )
    return rows


def closest_reading(base: Outcome, readings: dict[str, Outcome | str]) -> tuple[str, float]:
    """The reading whose fuzzy-PI numbers come closest to the paper's (mean |log ratio|
    over the paper's fuzzy-PI mean errors and lags), and that distance."""
    best, best_d = "preset", _distance(base)
    for key, res in readings.items():
        if isinstance(res, Outcome):
            d = _distance(res)
            if d < best_d:
                best, best_d = key, d
    return best, best_d


def _distance(outcome: Outcome) -> float:
    ds = []
    for n in RESULTS:
        if n.controller != "fuzzy-pi" or n.key not in ("mean_error_deg", "lag_s"):
            continue
        v = ours(outcome, n)
        r = ratio(v, n.value)
        ds.append(abs(math.log(r)) if math.isfinite(r) and r > 0 else 10.0)
    return sum(ds) / len(ds) if ds else math.inf


#: Twice the HTML page's 110 px per inch: sharp on high-density screens.
FIGURE_DPI = 220

#: The report's "redo any number" snippet (a test runs it).
REDO = """import prp3

path = prp3.paper.gate_path()
robot = prp3.paper.robot()
jt = robot.joint_trajectory(path.sample(n=3001))
r = prp3.paper.cascade("fuzzy-pi").simulate(jt.t, jt.motor_angle[:, 2])  # joint 3
print(r.metrics())"""


def _preset_system(surface: str) -> Any:
    """The fuzzy system a preset's ``surface`` names: its file (or, for a table that
    ``prp3 tune`` wrote, the ``.fis`` beside it), else the paper's."""
    from .. import fuzzy

    low = surface.lower()
    if low.endswith((".fis", ".fcl", ".fll")):
        return fuzzy.load(surface)
    if low.endswith("-surface.npz") and Path(surface[: -len("-surface.npz")] + ".fis").is_file():
        return fuzzy.load(surface[: -len("-surface.npz")] + ".fis")
    return paper.fis("corrected" if "corrected" in surface else "printed")


def figures(outcome: Outcome, out: Path, fmt_ext: str) -> list[tuple[str, str]]:
    """Write the paper's Figs. 3, 4, 5, 6, 8, 9, 12, 13, 14 (and the fuzzy gains)."""
    from ..plot import fuzzy as pf
    from ..plot import kinematics as pk
    from ..plot import planner as pp
    from ..plot import require_matplotlib
    from ..plot import servo as ps

    plt = require_matplotlib()
    ref = outcome.ref
    fis = _preset_system(str(outcome.preset.fuzzy.get("surface", "paper")))
    made: list[tuple[str, Any, str]] = [
        ("fig3", pp.profile_figure(ref.path.segments[1]), CAPTIONS["fig3"]),
        ("fig4", pp.axes_figure(ref.trajectory), CAPTIONS["fig4"]),
        ("fig5", pp.path_figure(ref.trajectory), CAPTIONS["fig5"]),
        ("fig6", pk.joint_figure(ref.joints), CAPTIONS["fig6"]),
        ("fig8", pf.membership_figure(fis), CAPTIONS["fig8"]),
        ("fig9", pf.surface_figure(fis), CAPTIONS["fig9"]),
    ]
    resp = {k: r.response for k, r in outcome.runs.items() if r.response is not None}
    for leg, name in ((3, "fig12"), (1, "fig13")):
        pair = {_CTRL[c]: resp[(leg, c)] for c in ("pi", "fuzzy-pi") if (leg, c) in resp}
        if pair:
            fig = ps.tracking_figure(pair, leg=leg)
            made.append((name, fig, CAPTIONS[name]))
    errs = {
        f"{_CTRL[c]}, joint {leg}": resp[(leg, c)] for leg in (3, 1) for c in ("pi", "fuzzy-pi") if (leg, c) in resp
    }
    if errs:
        made.append(("fig14", ps.error_figure(errs), CAPTIONS["fig14"]))
    if (3, "fuzzy-pi") in resp:
        made.append(("gains", ps.gains_figure(resp[(3, "fuzzy-pi")], _fine_gains(outcome)), CAPTIONS["gains"]))
    written = []
    for name, fig, caption in made:
        file = f"figures/{name}.{fmt_ext}"
        (out / "figures").mkdir(exist_ok=True)
        fig.savefig(out / file, dpi=FIGURE_DPI)
        plt.close(fig)
        written.append((file, caption))
    return written


def _fine_gains(outcome: Outcome, step: float = 1e-6) -> Any:
    """Joint 3's fuzzy-PI run recorded every ``step`` s up to 20 ms past its first K_P swing
    (None: no swings), so that the gains figure can resolve the ≈ 97 kHz cycle."""
    run = outcome.runs[(3, "fuzzy-pi")]
    first = run.metrics.get("kp_first_swing_s", math.nan)
    if not run.ok or not run.metrics.get("kp_swings") or not math.isfinite(first):
        return None
    ref = outcome.ref
    t = np.arange(0.0, min(float(ref.joints.t[-1]), first + 0.02), step)
    q = ref.robot.joint_trajectory(ref.path.sample(t)).motor_angle[:, 2]
    return build_cascade(outcome.preset, "fuzzy-pi").simulate(t, np.ascontiguousarray(q))


def summary(outcome: Outcome, readings: dict[str, Outcome | str]) -> list[str]:
    """Plain statements of what holds, computed from the runs (nothing here is fixed text
    about the outcome)."""
    verdicts = [verdict(v, n.value) for n, _, v in _comparisons(outcome, readings)]
    lines = [
        f"Of {len(verdicts)} comparisons, {verdicts.count('reproduced')} reproduce, {verdicts.count('close')} are "
        f"close and {verdicts.count('not reproduced')} do not reproduce (rule below)."
    ]
    pi3, fz3 = outcome.runs.get((3, "pi")), outcome.runs.get((3, "fuzzy-pi"))
    if pi3 and fz3 and pi3.ok and fz3.ok:
        lines.append(
            f"PI lag {fmt(pi3.metrics['lag_s'] * 1e3, 3)} ms on joint 3 against the paper's 40 ms: the position "
            "loop (28 s + 1.8)/s around a fast speed loop has its dominant pole near −28 rad/s, a lag near 36 ms."
        )
        d = abs(fz3.metrics["mean_error_deg"] - pi3.metrics["mean_error_deg"])
        lines.append(
            f"Under the preset's reading the fuzzy PI tracks like the PI (mean errors differ by {fmt(d, 2)} deg on "
            f"joint 3, lag {fmt(fz3.metrics['lag_s'] * 1e3, 3)} ms): its gains move (K_P in "
            f"[{fmt(fz3.metrics['kp_min'], 3)}, {fmt(fz3.metrics['kp_max'], 3)}]) but the inner speed loop (poles "
            "near 6·10⁵ rad/s) is four orders of magnitude faster than the position loop, so the speed "
            "controller's gains barely reach the joint angle."
        )
    sw = [(leg, r.metrics) for leg in (3, 1) if (r := outcome.runs.get((leg, "fuzzy-pi"))) and r.ok]
    sw = [(leg, m) for leg, m in sw if "kp_swings" in m]
    if sw:
        each = "; ".join(
            f"joint {leg}: {int(m['kp_swings'])} swings"
            + (f" from t = {fmt(m['kp_first_swing_s'], 4)} s" if m["kp_swings"] > 0 else "")
            for leg, m in sw
        )
        if max(m["kp_swings"] for _, m in sw) > 100:
            lines.append(
                "The fuzzy gains chatter: counted at every gain update, K_P swings between the bottom and top quarters "
                f"of its allowed range ({each}), twice per period of the inner speed loop's oscillation (≈ 97 kHz), "
                "which grows in mid-move until EC saturates. The cycle is in the model (exact inference, the sampled "
                "loop and an independent RK4 show it; prp3.servo documents it); it moves the joint angle by ≈ 10⁻⁵ deg."
            )
        else:
            lines.append(f"The fuzzy gains do not chatter (K_P swings, counted at every gain update: {each}).")
    failed = [k for k, r in readings.items() if isinstance(r, Outcome) and any(not x.ok for x in r.runs.values())]
    if failed:
        times = []
        for k in failed:
            res = readings[k]
            assert isinstance(res, Outcome)
            ts = [x.failure_time_s for x in res.runs.values() if x.failure_time_s is not None]
            times.append(f"{k} (t ≈ {fmt(min(ts), 3)} s)" if ts else k)
        lines.append("Readings whose fuzzy PI diverges: " + ", ".join(times) + ".")
    ff = readings.get("pi_velocity_feedforward")
    if isinstance(ff, Outcome) and (3, "pi") in ff.runs and ff.runs[(3, "pi")].ok:
        m = ff.runs[(3, "pi")].metrics
        lines.append(
            f"Beyond the paper, velocity feedforward brings the PI's lag on joint 3 to {fmt(m['lag_s'] * 1e3, 3)} ms "
            f"and its mean error to {fmt(m['mean_error_deg'], 3)} deg: the lag is structural, not a gain problem."
        )
    rows = implied_displacements(outcome)
    lines.append(
        "For a loop that lags by a constant delay, mean error ≈ −lag × net displacement / T; the paper's PI numbers "
        f"imply net displacements of {rows[0][1]} deg (joint 3) and {rows[1][1]} deg (joint 1), prp3's reference "
        f"moves {rows[0][2]} and {rows[1][2]} deg: the paper's joint curves (its Fig. 6, lost from the text) differ "
        "from prp3's reading of its robot, so prp3 cannot reproduce its mean errors from the printed data."
    )
    return lines


def reading_section(outcome: Outcome, readings: dict[str, Outcome | str]) -> Section:
    """The reading study: each reading's headline numbers, the unstated conventions, and
    the displacements the paper's PI numbers imply."""
    best, dist = closest_reading(outcome, readings)
    rrows: list[list[str]] = []
    rrows += _reading_rows("preset", "preset (as read by prp3)", outcome, outcome)
    for r in READINGS:
        if r.key in readings:
            rrows += _reading_rows(r.key, r.title, readings[r.key], outcome)
    conv_rows = []
    for title, leg_map, sign in CONVENTIONS:
        for n in RESULTS:
            # The sign convention changes only the mean errors (and not the improvements).
            if n.joint is None or (sign < 0 and n.key != "mean_error_deg"):
                continue
            v = ours(outcome, n, leg_map, sign)
            conv_rows.append(
                [title, _LABEL[n.key], str(n.joint), _CTRL[n.controller], fmt(n.value), fmt(v), verdict(v, n.value)]
            )
    return Section(
        "Reading study",
        [
            "Each row changes one reading of the paper and reruns joints 3 and 1 (the paper's simulated joints).",
            f"Closest to the paper's fuzzy-PI mean errors and lags: '{best}' "
            f"(mean |ln ratio| {fmt(dist, 3)}; 0 would be exact).",
            "No reading is tuned to the paper's numbers; rows marked 'beyond the paper' show what "
            "actually reduces the lag.",
        ],
        [
            footnoted(
                Table(
                    "Headline numbers under each reading",
                    [
                        "reading",
                        "controller",
                        "joint",
                        "mean error (deg)",
                        "lag (s)",
                        "adjustment time (s)",
                        "note",
                    ],
                    rrows,
                ),
                6,
            ),
            Table(
                "Unstated conventions, applied to the preset's runs",
                ["convention", "quantity", "paper joint", "controller", "paper", "prp3", "verdict"],
                conv_rows,
            ),
            Table(
                "Mean error ≈ −lag × net displacement / T: the paper's PI numbers imply these net joint "
                "displacements (deg)",
                ["joint", "implied by the paper", "prp3's reference", "prp3: −lag·net/T", "prp3: mean error"],
                implied_displacements(outcome),
            ),
        ],
    )


def build_document(
    outcome: Outcome,
    readings: dict[str, Outcome | str],
    figs: list[tuple[str, str]],
    tuning: list[dict[str, Any]] | None = None,
) -> Document:
    intro = [
        f'prp3 {__version__} redoes the study of "Trajectory Tracking Control of 3-PRP Parallel Robot Based on '
        f"Fuzzy PI\" on the preset '{outcome.preset.name}' and sets every number of the paper's section 4 beside "
        "its own. The readings of ambiguous passages are [the project's readings of the paper](readings.md) "
        "(docs/readings.md); each alternative is run below.",
        f"Verdict rule — {RULE}",
    ]
    table = footnoted(
        Table(
            "The paper's numbers beside prp3's",
            ["quantity", "joint", "controller", "paper", "prp3", "prp3 / paper", "verdict", "reason prp3 can show"],
            comparison_rows(outcome, readings),
        ),
        7,
    )
    lag_note = (
        "The paper's lags as fractions of 0.3 s: "
        + ", ".join(f"{_CTRL[c]} joint {j}: {v} %" for (c, j), v in LAG_FRACTIONS_PCT.items())
        + " (consistent with its lags)."
    )
    all_rows = []
    for leg in (1, 2, 3):
        for c in ("pi", "fuzzy-pi"):
            run = outcome.runs.get((leg, c))
            if run is None:
                continue
            if not run.ok:
                all_rows.append([str(leg), _CTRL[c]] + ["—"] * len(HEADLINE) + [run.failure or ""])
                continue
            all_rows.append([str(leg), _CTRL[c]] + [fmt(run.metrics.get(k)) for k in HEADLINE] + [""])
    q = outcome.ref.joints.q
    gap = float(abs(q[:, 0] - q[:, 1]).max())
    joints = Section(
        "All joints",
        [
            f"Legs 1 and 2 are mirror images about the x–z plane: on this preset max |q1 − q2| = {gap:.3g} mm "
            "(rounding only on the paper's y = 0 path), so their runs agree."
        ],
        [
            footnoted(
                Table(
                    "Servo metrics per joint",
                    ["joint", "controller", *(_HEADER[k] for k in HEADLINE), "note"],
                    all_rows,
                ),
                len(HEADLINE) + 2,
            )
        ],
    )
    reading_sec = reading_section(outcome, readings)
    tuned = [tuning_section(tuning)] if tuning else []
    return Document(
        "prp3 reproduction report",
        intro,
        [
            Section("Summary", summary(outcome, readings)),
            Section("The paper's results", [lag_note], [table]),
            joints,
            reading_sec,
            *tuned,
            Section("Figures", [], [], figs),
            Section(
                "Redo any number",
                ["Every number above comes from prp3's public API; for instance joint 3 under the fuzzy PI:"],
                code=[REDO],
            ),
        ],
        footer_lines(),
    )


def metrics_json(
    outcome: Outcome, readings: dict[str, Outcome | str], tuning: list[dict[str, Any]] | None = None
) -> dict[str, Any]:
    joints: dict[str, dict[str, Any]] = {}
    for (leg, c), run in sorted(outcome.runs.items()):
        joints.setdefault(str(leg), {})[c] = run_dict(run)
    for name, entry in joints.items():
        if "pi" in entry and "fuzzy-pi" in entry:
            entry["improvement_pct"] = improvement(outcome, int(name))
    rd: dict[str, Any] = {}
    for key, res in readings.items():
        if isinstance(res, str):
            rd[key] = {"failed": res}
        else:
            per_leg: dict[str, dict[str, Any]] = {}
            for (leg, c), r in sorted(res.runs.items()):
                per_leg.setdefault(str(leg), {})[c] = run_dict(r)
            rd[key] = {"preset": res.preset.to_dict(), "joints": per_leg}
    cleaned: dict[str, Any] = _clean(
        {
            "prp3_version": __version__,
            "preset": outcome.preset.to_dict(),
            "joints": joints,
            "paper": paper_dict(),
            "comparison": comparison_json(outcome, readings),
            "readings": rd,
            **({"tuning": tuning} if tuning else {}),
        }
    )
    return cleaned


def improvement(outcome: Outcome, leg: int) -> float:
    return outcome.metric(leg, "fuzzy-pi", "improvement_pct")


def write(
    outcome: Outcome,
    readings: dict[str, Outcome | str],
    out: Path,
    fmt_ext: str = "png",
    plots: bool = True,
    tuning: list[dict[str, Any]] | None = None,
) -> Written:
    """Write figures, report.md, report.html and metrics.json into ``out`` (with the tuning
    study's section and rows when given)."""
    figs = figures(outcome, out, fmt_ext) if plots else []
    doc = build_document(outcome, readings, figs, tuning)
    if not plots:
        doc.sections[-2].paragraphs.append("This run drew no figures (--no-plots, or matplotlib is not installed).")
    csvs = write_csvs(outcome, out)
    readings_file = write_readings(out)
    (out / "report.md").write_text(markdown(doc), encoding="utf-8")
    (out / "report.html").write_text(html_page(doc, out), encoding="utf-8")
    data = metrics_json(outcome, readings, tuning)
    (out / "metrics.json").write_text(json.dumps(data, indent=2, allow_nan=False), encoding="utf-8")
    return Written(["report.md", "report.html", "metrics.json", readings_file, *csvs, *[f for f, _ in figs]])
