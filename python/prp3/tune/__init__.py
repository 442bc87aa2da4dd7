"""Controller design and tuning of the cascade: loop margins (:func:`margins`), PI design
from a crossover and a phase margin (:func:`design_pi`), and numerical, optionally robust,
tuning of any float option by differential evolution (:func:`optimise`).

Quick start::

    import prp3
    m = prp3.tune.margins(prp3.paper.cascade("pi"))
    print(m.speed.phase_margin_deg, m.position.crossover_rad_s)

Method notes and the study of the paper's question: ``docs/tuning.md``.
"""

from __future__ import annotations

from .design import PIDesign, design_pi
from .loops import LoopGains
from .margins import LoopMargins, Margins, margins
from .objective import OBJECTIVES, Constraints, JointReference, paper_reference
from .optimise import optimise
from .plants import PLANT_SPREADS, perturbed_plants
from .result import Evaluation, OptimiseResult

__all__ = [
    "OBJECTIVES",
    "PLANT_SPREADS",
    "Evaluation",
    "OptimiseResult",
    "optimise",
    "perturbed_plants",
    "Constraints",
    "JointReference",
    "LoopGains",
    "LoopMargins",
    "Margins",
    "PIDesign",
    "design_pi",
    "margins",
    "paper_reference",
]
