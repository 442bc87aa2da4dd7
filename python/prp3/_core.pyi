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

# --- fuzzy ---

_VarT = tuple[str, tuple[float, float], list[tuple[str, str, list[float]]]]
_RuleT = tuple[list[int], list[int], float, bool]

DEFAULT_SURFACE_SIDE: int

@final
class Fis:
    def __new__(cls, text: str) -> Fis: ...
    @staticmethod
    def build(
        name: str,
        kind: str,
        methods: tuple[str, str, str, str, str],
        resolution: str,
        out_of_range: str,
        inputs: list[_VarT],
        outputs: list[_VarT],
        rules: list[_RuleT],
    ) -> Fis: ...
    @staticmethod
    def paper(variant: str) -> Fis: ...
    @staticmethod
    def from_fis_text(text: str) -> Fis: ...
    def to_fis_text(self) -> str: ...
    @staticmethod
    def from_fcl_text(text: str) -> Fis: ...
    def to_fcl_text(self) -> str: ...
    def parts(
        self,
    ) -> tuple[
        str,
        str,
        tuple[str, str, str, str, str],
        str,
        str,
        list[_VarT],
        list[_VarT],
        list[_RuleT],
    ]: ...
    @property
    def n_inputs(self) -> int: ...
    @property
    def n_outputs(self) -> int: ...
    def evaluate(self, inputs: _F) -> _F: ...
    def membership(self, output: bool, index: int, x: _F) -> _F: ...
    def with_options(self, resolution: str, out_of_range: str) -> Fis: ...
    def surface(self, nx: int, ny: int, method: str) -> Surface: ...
    def __getnewargs__(self) -> tuple[str]: ...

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
