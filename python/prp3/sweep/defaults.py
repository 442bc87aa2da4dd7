"""The default robustness studies (what ``prp3 sweep`` runs with no options)."""

from __future__ import annotations

from .spec import Perturbation, Study, parse_spread

__all__ = ["DEFAULT_CONTROLLERS", "default_spreads", "default_study"]

#: Controllers each study runs when none are named.
DEFAULT_CONTROLLERS: dict[str, tuple[str, ...]] = {
    "gate": ("quintic", "septic"),
    "servo": ("pi", "fuzzy-pi"),
}

#: Samples of the default study when none are asked for.
DEFAULT_SAMPLES: dict[str, int] = {"gate": 1000, "servo": 200}

#: The gate-path study's default spreads: ±10 % on every duration, ±2 mm on lift/lower.
GATE_SPREADS = (
    "path.t1=10%",
    "path.t2=10%",
    "path.t3=10%",
    "path.lift+=uniform(-2, 2)",
    "path.lower+=uniform(-2, 2)",
)


def default_study(name: str = "gate") -> Study:
    """The default study of ``name`` with its default controllers."""
    return Study(name, DEFAULT_CONTROLLERS[name])


def default_spreads(name: str = "gate") -> list[Perturbation]:
    """The default perturbations of study ``name``."""
    table = {"gate": GATE_SPREADS}
    return [parse_spread(s) for s in table[name]]
