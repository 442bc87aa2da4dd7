"""Perturbed plants for robust tuning, drawn by the sweep's machinery (ChaCha20 per
sample, :mod:`prp3.sweep`), so every candidate meets the same plants (common random
numbers) and a seed gives the same plants anywhere."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from .._arrays import _invalid, integer
from ..servo import Cascade

__all__ = ["PLANT_SPREADS", "perturbed_plants"]

#: The default spreads: every coefficient of the paper's motor ±20 % (the sweep's).
PLANT_SPREADS = ("plant.b1=20%", "plant.b0=20%", "plant.a4=20%", "plant.a3=20%", "plant.a2=20%", "plant.a1=20%")

#: Where each plant parameter sits: (numerator or denominator, index from the end).
_SLOTS = {
    "plant.b1": ("num", 2),
    "plant.b0": ("num", 1),
    "plant.a4": ("den", 5),
    "plant.a3": ("den", 4),
    "plant.a2": ("den", 3),
    "plant.a1": ("den", 2),
}


def _draw(spreads: Sequence[str], samples: int, seed: int) -> tuple[list[str], Any, dict[str, float]]:
    """The sweep's draws of ``spreads`` for samples 0..samples−1 (names, values, nominals)."""
    from .. import sweep

    perturbations = [sweep.parse_spread(s) for s in spreads]
    for p in perturbations:
        if p.parameter not in _SLOTS and p.parameter != "plant.gain":
            allowed = ", ".join(["plant.gain", *_SLOTS])
            raise _invalid("spreads", repr(p.parameter), f"a plant parameter: {allowed}")
    # The cheapest run that draws them: the PI on one joint (the draws do not depend on it).
    study = sweep.Study("servo", ("pi",), options={"joints": "3"})
    nominal = {p.name: p.nominal for p in study.parameters}
    result = sweep.run(study, perturbations, samples=samples, seed=seed)
    return list(result.parameters), result.drawn, nominal


def perturbed_plants(
    cascade: Cascade, samples: int, seed: int, spreads: Iterable[str] = PLANT_SPREADS
) -> list[dict[str, Any]]:
    """``samples`` perturbed copies of ``cascade``'s plant, as plant options.

    Parameters
    ----------
    cascade : Cascade
        Its transfer-function plant (numerator of degree ≤ 1, denominator of degree 4, as
        the paper's) is perturbed by the factor each draw makes on the paper's nominal.
    samples : int
        Plants (≥ 1).
    seed : int
        The sweep's seed.
    spreads : iterable of str
        Sweep spreads on ``plant.*`` parameters (:func:`prp3.sweep.parse_spread`).

    Returns
    -------
    list of dict
        ``{"plant_num": [...], "plant_den": [...]}`` per sample, in sample order.

    Raises
    ------
    InvalidParameterError
        A spread on a non-plant parameter, or a plant of another structure (``samples``).
    """
    n = integer("samples", samples, 1, 100_000)
    s = cascade.settings
    num, den = list(map(float, s["plant_num"])), list(map(float, s["plant_den"]))
    if not num or len(num) > 2 or len(den) != 5:
        raise _invalid(
            "samples",
            n,
            "0 for this plant: robust tuning perturbs a transfer-function plant shaped as the paper's "
            "(numerator of degree <= 1, denominator of degree 4)",
        )
    num = [0.0] * (2 - len(num)) + num
    names, drawn, nominal = _draw(list(spreads), n, int(seed))
    out = []
    for row in drawn:
        pn, pd = list(num), list(den)
        for name, value in zip(names, row):
            factor = float(value) / nominal[name] if nominal[name] != 0.0 else 1.0
            if name == "plant.gain":
                pn = [x * float(value) for x in pn]
                continue
            part, back = _SLOTS[name]
            (pn if part == "num" else pd)[-back] *= factor
        out.append({"plant_num": pn, "plant_den": pd})
    return out
