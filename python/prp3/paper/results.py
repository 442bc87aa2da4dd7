"""The paper's reported results (section 4, text beside Figs. 12–14), to set beside prp3's.

Joint numbers are the paper's: "the third and the first joints". Lags are the paper's
"hysteresis times"; "adjustment time" is the time after which the controller "started to
track". Improvements are the paper's relative reductions of the mean error.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PaperNumber:
    """One number the paper prints: ``key`` (a metrics key), joint, controller, value, unit
    and where it is printed."""

    key: str
    joint: int | None
    controller: str
    value: float
    unit: str
    quote: str


#: Every number of the paper's section 4 (docs/readings.md §5).
RESULTS: tuple[PaperNumber, ...] = (
    PaperNumber(
        "adjustment_time_s",
        None,
        "pi",
        0.06,
        "s",
        "PI ... started to track ... after the adjustment time of 0.06s",
    ),
    PaperNumber(
        "adjustment_time_s",
        None,
        "fuzzy-pi",
        0.015,
        "s",
        "fuzzy PI ... begins to track ... after the adjustment time of 0.015s",
    ),
    PaperNumber(
        "lag_s",
        3,
        "pi",
        0.040,
        "s",
        "hysteresis times ... in the third and the first joints are 40 ms and 37 ms",
    ),
    PaperNumber(
        "lag_s",
        1,
        "pi",
        0.037,
        "s",
        "hysteresis times ... in the third and the first joints are 40 ms and 37 ms",
    ),
    PaperNumber("lag_s", 3, "fuzzy-pi", 0.010, "s", "fuzzy PI: hysteresis times ... are 10 ms and 5 ms"),
    PaperNumber("lag_s", 1, "fuzzy-pi", 0.005, "s", "fuzzy PI: hysteresis times ... are 10 ms and 5 ms"),
    PaperNumber(
        "mean_error_deg",
        3,
        "pi",
        -1.4139,
        "deg",
        "mean tracking errors ... PI ... -1.4139 degrees and +9.9592 degrees",
    ),
    PaperNumber(
        "mean_error_deg",
        1,
        "pi",
        9.9592,
        "deg",
        "mean tracking errors ... PI ... -1.4139 degrees and +9.9592 degrees",
    ),
    PaperNumber("mean_error_deg", 3, "fuzzy-pi", -0.8503, "deg", "fuzzy PI ... -0.8503 degrees and +2.2869 degrees"),
    PaperNumber("mean_error_deg", 1, "fuzzy-pi", 2.2869, "deg", "fuzzy PI ... -0.8503 degrees and +2.2869 degrees"),
    PaperNumber("improvement_pct", 3, "fuzzy-pi", 39.9, "%", "tracking precision ... enhanced by 39.9% and 77%"),
    PaperNumber("improvement_pct", 1, "fuzzy-pi", 77.0, "%", "tracking precision ... enhanced by 39.9% and 77%"),
)

#: The paper's lags as fractions of the 0.3 s period (printed beside the lags; they check).
LAG_FRACTIONS_PCT = {("pi", 3): 13.3, ("pi", 1): 12.3, ("fuzzy-pi", 3): 3.3, ("fuzzy-pi", 1): 1.6}


def as_dict() -> list[dict[str, object]]:
    """The results as plain dicts (for metrics.json)."""
    return [
        {
            "key": r.key,
            "joint": r.joint,
            "controller": r.controller,
            "value": r.value,
            "unit": r.unit,
            "quote": r.quote,
        }
        for r in RESULTS
    ]
