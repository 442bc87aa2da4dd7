# Stubs of the Rust extension module prp3._core. Kept by hand; checked by mypy.stubtest.
from typing import final

import numpy as np
from numpy.typing import NDArray

__version__: str
MAX_SAMPLES: int

_F = NDArray[np.float64]
_P3 = tuple[float, float, float]

@final
class Motion:
    def __new__(cls, profile_name: str, distance: float, duration: float) -> Motion: ...
    @staticmethod
    def from_peak_velocity(profile_name: str, distance: float, v_max: float) -> Motion: ...
    @staticmethod
    def from_peak_acceleration(profile_name: str, distance: float, a_max: float) -> Motion: ...
    @staticmethod
    def from_limits(profile_name: str, distance: float, v_max: float, a_max: float) -> Motion: ...
    @property
    def profile(self) -> str: ...
    @property
    def distance(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def peak_velocity(self) -> float: ...
    @property
    def peak_acceleration(self) -> float: ...
    @property
    def peak_jerk(self) -> float: ...
    def sample(self, t: _F) -> tuple[_F, _F, _F, _F]: ...
    def __getnewargs__(self) -> tuple[str, float, float]: ...

@final
class GatePath:
    def __new__(
        cls,
        profile_name: str,
        start: _P3,
        end: _P3,
        lift: float,
        lower: float,
        durations: _P3,
        overlaps: tuple[float, float],
    ) -> GatePath: ...
    @staticmethod
    def from_limits(
        profile_name: str,
        start: _P3,
        end: _P3,
        lift: float,
        lower: float,
        v_max: _P3,
        a_max: _P3,
        blend: float,
    ) -> GatePath: ...
    @property
    def profile(self) -> str: ...
    @property
    def start(self) -> _P3: ...
    @property
    def end(self) -> _P3: ...
    @property
    def lift(self) -> float: ...
    @property
    def lower(self) -> float: ...
    @property
    def durations(self) -> _P3: ...
    @property
    def overlaps(self) -> tuple[float, float]: ...
    @property
    def start_times(self) -> _P3: ...
    @property
    def duration(self) -> float: ...
    def sampled_peaks(self, n: int) -> tuple[_P3, _P3]: ...
    def sample(self, t: _F) -> tuple[_F, _F, _F]: ...
    def __getnewargs__(
        self,
    ) -> tuple[str, _P3, _P3, float, float, _P3, tuple[float, float]]: ...

def paper_gate_path() -> GatePath: ...
def adept_gate_path() -> GatePath: ...

# --- kinematics ---
_Stroke = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
_Pts = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]

@final
class Robot:
    @staticmethod
    def spatial(
        rail_radius: float,
        link_length: float,
        platform_radius: float,
        leg_angles_deg: _P3,
        branch: str,
        stroke: _Stroke,
        min_serial: float,
        min_parallel: float,
        transmission_deg_per_mm: float,
    ) -> Robot: ...
    @staticmethod
    def planar(
        rail_points: _Pts,
        rail_angles_deg: _P3,
        slot_points: _Pts,
        slot_angles_deg: _P3,
        length_scale: float,
        mode: str,
        stroke: _Stroke,
        min_serial: float,
        min_parallel: float,
        transmission_deg_per_mm: float,
    ) -> Robot: ...
    @property
    def kind(self) -> str: ...
    @property
    def params(self) -> dict[str, object]: ...
    @property
    def transmission_deg_per_mm(self) -> float: ...
    @property
    def pose_labels(self) -> tuple[str, str, str]: ...
    def inverse(self, pose: _F) -> _F: ...
    def forward_solutions(self, q: _F) -> tuple[_F, _F]: ...
    def jacobian(self, pose: _F) -> _F: ...
    def constraint_jacobians(self, pose: _F) -> tuple[_F, _F]: ...
    def condition(self, pose: _F) -> _F: ...
    def singularity(self, pose: _F) -> tuple[_F, _F]: ...
    def survey(self, pose: _F) -> _F: ...
    def joint_rates(self, t: _F | None, pose: _F, pose_dot: _F, pose_ddot: _F) -> tuple[_F, _F, _F]: ...

def paper_robot() -> Robot: ...
def paper_planar_robot() -> Robot: ...

# --- fuzzy ---

_VarT = tuple[str, tuple[float, float], list[tuple[str, str, list[float]]]]
_RuleT = tuple[list[int], list[int], float, bool]

DEFAULT_SURFACE_SIDE: int

def surface_cache_dir() -> str | None: ...
def clear_surface_memory() -> None: ...

@final
class Fis:
    def __new__(cls, text: str) -> Fis: ...
    @staticmethod
    def build(
        name: str,
        kind: str,
        methods: tuple[str, str, str, str, str],
        resolution: str,
        sampling: str,
        out_of_range: str,
        no_rule_fired: list[str],
        inputs: list[_VarT],
        outputs: list[_VarT],
        rules: list[_RuleT],
    ) -> Fis: ...
    @staticmethod
    def paper(variant: str) -> Fis: ...
    @staticmethod
    def read(text: str, format: str, dialect: str, no_rule_fired: str) -> Fis: ...
    @staticmethod
    def sniff(text: str) -> str | None: ...
    def write(self, format: str) -> str: ...
    def parts(
        self,
    ) -> tuple[
        str,
        str,
        tuple[str, str, str, str, str],
        str,
        str,
        str,
        list[str],
        list[_VarT],
        list[_VarT],
        list[_RuleT],
    ]: ...
    @property
    def n_inputs(self) -> int: ...
    @property
    def n_outputs(self) -> int: ...
    def evaluate(self, inputs: _F, threads: int) -> _F: ...
    def membership(self, output: bool, index: int, x: _F) -> _F: ...
    def with_options(self, resolution: str, sampling: str, out_of_range: str, no_rule_fired: list[str]) -> Fis: ...
    def surface(
        self, nx: int, ny: int, method: str, measure_error: bool, cache: bool = True
    ) -> tuple[Surface, str]: ...

@final
class Surface:
    def __new__(
        cls,
        x_range: tuple[float, float],
        y_range: tuple[float, float],
        nx: int,
        ny: int,
        n_outputs: int,
        method: str,
        values: list[float],
        max_error: list[float],
    ) -> Surface: ...
    def evaluate(self, inputs: _F) -> _F: ...
    @property
    def max_error(self) -> list[float]: ...
    @property
    def shape(self) -> tuple[int, int, int]: ...
    @property
    def x_range(self) -> tuple[float, float]: ...
    @property
    def y_range(self) -> tuple[float, float]: ...
    @property
    def method(self) -> str: ...
    @property
    def values(self) -> list[float]: ...
    def __getnewargs__(
        self,
    ) -> tuple[
        tuple[float, float],
        tuple[float, float],
        int,
        int,
        int,
        str,
        list[float],
        list[float],
    ]: ...

def _panic_inside_run(message: str) -> None: ...

# --- servo ---
MAX_OPTION_ENTRIES: int

@final
class Cascade:
    def __new__(cls, controller: str, preset: str = "paper", options: dict[str, object] | None = None) -> Cascade: ...
    @property
    def controller(self) -> str: ...
    def options(self) -> dict[str, object]: ...
    def plant(self) -> tuple[_F, _F, _F, _F]: ...
    def stability(self, over_range: bool = False) -> tuple[float, float | None, bool]: ...
    def max_stable_step(self) -> float | None: ...
    def simulate(
        self, t: _F, q_ref: _F, q_dot_ref: _F | None = None, q_ddot_ref: _F | None = None
    ) -> dict[str, object]: ...
    def simulate_metrics(
        self, t: _F, q_ref: _F, q_dot_ref: _F | None = None, q_ddot_ref: _F | None = None
    ) -> dict[str, float]: ...
    def simulate_leg(self, leg: int, record_step_s: float) -> dict[str, object]: ...

def servo_metrics(
    t: _F,
    reference: _F,
    output: _F,
    speed: _F,
    u: _F,
    kp: _F,
    ki: _F,
    band: float,
    lag_max_s: float,
    lag_resolution_s: float,
    kp_swings: int = 0,
    kp_first_swing_s: float = ...,
) -> dict[str, float]: ...
def cascade_options() -> list[dict[str, object]]: ...
def servo_names() -> tuple[list[str], list[str]]: ...
def discretise(a: _F, b: _F, dt: float, method: str) -> tuple[_F, _F, _F]: ...
def realise(num: list[float], den: list[float]) -> tuple[_F, _F, _F, float]: ...
def paper_surface_table(corrected: bool) -> tuple[_F, _F, _F, _F]: ...
def simulate_many(
    cascades: list[Cascade],
    t: _F,
    q_ref: _F,
    threads: int = 0,
    q_dot_ref: _F | None = None,
    q_ddot_ref: _F | None = None,
) -> list[dict[str, object]]: ...

# --- sweep ---
_Study = tuple[str, list[str], list[tuple[str, float]], list[tuple[str, str]]]
_Perturbation = tuple[str, str, list[float], list[float], str]

SWEEP_STUDIES: list[str]
MAX_SWEEP_SAMPLES: int

def sweep_describe(
    study: _Study,
) -> tuple[list[tuple[str, str, float, str]], list[str], list[str]]: ...
def sweep_run(
    study: _Study,
    perturbations: list[_Perturbation],
    seed: int,
    samples: list[int],
    threads: int = 0,
    progress: object | None = None,
) -> tuple[NDArray[np.uint64], _F, _F, list[tuple[int, int, str, str]], bool]: ...
