"""The typed keyword options of :class:`prp3.Cascade`, generated from the core's
options table by ``scripts/gen-cascade-options``: do not edit by hand."""

from __future__ import annotations

from collections.abc import Sequence
from os import PathLike
from typing import Any, Literal, TypedDict

from .fuzzy import Fis, Surface

SurfaceNames = Literal["paper", "paper-corrected", "paper-exact", "paper-corrected-exact", "zero"]


class CascadeOptions(TypedDict, total=False):
    """Every keyword option of :class:`prp3.Cascade`."""

    preset: Literal["paper", "digital-drive"]
    plant: Any
    method: Literal["exact", "trapezoidal", "sampled"]
    plant_num: Sequence[float]
    plant_den: Sequence[float]
    plant_a: Sequence[Sequence[float]]
    plant_b: Sequence[float]
    plant_c: Sequence[float]
    position_kp: float
    position_ki: float
    speed_kp: float
    speed_ki: float
    k_e: float
    k_ec: float
    k_up: float
    k_ui: float
    input_scaling: Literal["multiply", "divide"]
    output_scaling: Literal["normalised", "raw"]
    ec: Literal["analytic", "difference"]
    ec_filter_s: float
    ec_filter: float
    input_range: float
    output_range: float
    surface: SurfaceNames | Fis | Surface | PathLike[str]
    integral_form: Literal["outside", "inside"]
    step_s: float
    step: float
    position_every: int
    fuzzy_every: int
    discretisation: Literal["zoh", "foh", "tustin"]
    computation_delay: bool
    velocity_feedforward: float
    acceleration_feedforward: float
    saturation: float | None
    anti_windup: Literal["none", "clamping", "back-calculation"]
    back_calculation_gain: float
    load: float | None
    load_time_s: float
    load_time: float
    encoder_resolution_deg: float
    encoder_resolution: float
    angle_noise_deg: float
    angle_noise: float
    speed_noise_deg_s: float
    speed_noise: float
    seed: int
    transmission: float
    divergence_bound_deg: float
    divergence_bound: float
    allow_unstable: bool
    duration_s: float
    duration: float
    record_step_s: float
    record_step: float
    band: float
    lag_max_s: float
    lag_max: float
    lag_resolution_s: float
    lag_resolution: float
