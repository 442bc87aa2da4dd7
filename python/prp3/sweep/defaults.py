"""The default robustness studies (what ``prp3 sweep`` runs with no options)."""

from __future__ import annotations

from .._arrays import text
from .spec import Perturbation, Study, parse_spread

__all__ = ["DEFAULT_CONTROLLERS", "default_spreads", "default_study"]

#: Controllers each study runs when none are named.
DEFAULT_CONTROLLERS: dict[str, tuple[str, ...]] = {
    "gate": ("quintic", "septic"),
    "servo": ("pi", "fuzzy-pi"),
}

#: Samples of the default study when none are asked for.
DEFAULT_SAMPLES: dict[str, int] = {"gate": 1000, "servo": 100}

#: The gate-path study's default spreads: ±10 % on every duration, ±2 mm on lift/lower.
GATE_SPREADS = (
    "path.t1=10%",
    "path.t2=10%",
    "path.t3=10%",
    "path.lift+=uniform(-2, 2)",
    "path.lower+=uniform(-2, 2)",
)


#: The servo study's default spreads (the paper preset's robustness study): every plant
#: coefficient ±20 % (the paper's "unstable factors"), kinematic errors of the robot
#: (link length and rail radius, sd 0.5 mm; leg 3's rail angle, sd 0.2°) that the
#: controller does not know of, and ±5 % on the traverse time.
SERVO_SPREADS = (
    "plant.b1=20%",
    "plant.b0=20%",
    "plant.a4=20%",
    "plant.a3=20%",
    "plant.a2=20%",
    "plant.a1=20%",
    "geometry.link_length+=normal(0, 0.5)",
    "geometry.rail_radius+=normal(0, 0.5)",
    "geometry.leg3_angle_deg+=normal(0, 0.2)",
    "path.t2=5%",
)


def default_study(name: str = "servo") -> Study:
    """The default study of ``name`` (``"servo"`` or ``"gate"``) with its default controllers."""
    return Study(name, DEFAULT_CONTROLLERS[text("name", name, tuple(DEFAULT_CONTROLLERS))])


def default_spreads(name: str = "servo") -> list[Perturbation]:
    """The default perturbations of study ``name``."""
    table = {"gate": GATE_SPREADS, "servo": SERVO_SPREADS}
    return [parse_spread(s) for s in table[text("name", name, tuple(table))]]
