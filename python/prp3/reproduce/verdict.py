"""How a prp3 number is judged against the paper's: the rule is fixed here, in one place,
and printed in every report."""

from __future__ import annotations

import math

#: Relative tolerance for "reproduced".
REPRODUCED = 0.10
#: Ratio band (same sign) for "close".
CLOSE = (0.5, 2.0)

RULE = (
    f"reproduced: same sign and within ±{REPRODUCED:.0%} of the paper's value; "
    f"close: same sign and a ratio within [{CLOSE[0]}, {CLOSE[1]}]; otherwise not reproduced."
)


def ratio(ours: float, paper: float) -> float:
    """ours / paper (nan when the paper's value is 0 or ours is not finite)."""
    if paper == 0 or not math.isfinite(ours):
        return math.nan
    return ours / paper


def verdict(ours: float, paper: float) -> str:
    """``"reproduced"``, ``"close"`` or ``"not reproduced"`` by :data:`RULE`."""
    r = ratio(ours, paper)
    if not math.isfinite(r) or r <= 0:
        return "not reproduced"
    if abs(r - 1.0) <= REPRODUCED:
        return "reproduced"
    if CLOSE[0] <= r <= CLOSE[1]:
        return "close"
    return "not reproduced"
