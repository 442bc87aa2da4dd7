"""The paper's fuzzy PI rule base (section 3, tables 1 and 2)."""

from __future__ import annotations

from .. import _core
from .._arrays import text
from ..fuzzy import Fis

#: Table 2, row EC = NM, column E = NS: printed "PM" among NB/NM/NS neighbours, almost
#: surely a typo for "NM" (docs/readings.md §3). ``fis("corrected")`` uses NM.
TYPO = {"table": 2, "row": "NM", "column": "NS", "printed": "PM", "corrected": "NM"}


def fis(variant: str = "printed") -> Fis:
    """The paper's fuzzy PI system.

    Inputs E and EC on [−6, 6], outputs ΔK_P (``dKp``) and ΔK_I (``dKi``) on [−60, 60],
    seven gaussian sets NB … PB per variable with centres evenly spaced and σ such that
    neighbours cross at ½ (σ = 0.8493 on the inputs, 8.493 on the outputs; the paper
    prints only "Gaussian"), rule tables 1 and 2 (rows EC, columns E), Mamdani min
    inference, max aggregation, centroid (computed exactly).

    Parameters
    ----------
    variant : {"printed", "corrected"}
        Table 2 as printed (default) or with the suspected typo (row NM, column NS: PM)
        read as NM — see :data:`TYPO`.
    """
    return Fis._wrap(_core.Fis.paper(text("variant", variant, ("printed", "corrected"))))
