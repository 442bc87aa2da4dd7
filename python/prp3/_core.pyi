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
) -> tuple[
    NDArray[np.uint64], _F, _F, list[tuple[int, int, str, str]], bool
]: ...
