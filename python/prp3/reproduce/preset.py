"""Presets of the reproduction: every parameter of one run (path, robot, servo loops,
simulation grid), built in or read from a TOML file.

A TOML preset has the sections ``[path]``, ``[robot]``, ``[servo]``, ``[fuzzy]`` and
``[simulation]``; each key overrides the built-in paper preset's value. Unknown sections or
keys, and values out of range, are refused with the offending name.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._files import read_toml
from ..errors import Prp3Error
from ..servo import SURFACE_SUFFIXES


class PresetError(Prp3Error, ValueError):
    """A preset that cannot be used: unknown name, unknown key, or a value out of range."""


#: The built-in paper preset. Numbers trace to the paper (section 2.2, Table 3) through the
#: objects they build; readings of ambiguous passages follow docs/readings.md.
PAPER: dict[str, dict[str, Any]] = {
    "path": {
        "start": [305.0, 0.0, -450.0],  # mm, section 2.2
        "end": [-305.0, 0.0, -450.0],  # mm, section 2.2
        "lift": 25.0,  # mm, S1
        "lower": 25.0,  # mm, S3
        "durations": [0.1, 0.2, 0.1],  # s, T1, T2, T3
        "overlaps": [0.05, 0.05],  # s: printed T = 0.3 s (docs/readings.md §1)
        "profile": "quintic",  # the 3-4-5 polynomial, eq. 2
    },
    "robot": {},  # prp3.paper.robot() as it is (docs/readings.md §2)
    "servo": {},  # prp3.paper.cascade(...) defaults (Table 3)
    "fuzzy": {},  # fuzzy-PI options on top of [servo]
    "simulation": {
        "record_step_s": 1e-4,  # the grid results and metrics are computed on
        "joints": [1, 2, 3],  # legs simulated (the paper: 1 and 3; 2 equals 1)
        "hold_s": 0.0,  # time the end pose is held after the motion (paper: t = 0.3 s)
    },
}


@dataclass(frozen=True)
class Preset:
    """One complete parameter set of a reproduction run."""

    name: str
    sections: dict[str, dict[str, Any]] = field(default_factory=lambda: copy.deepcopy(PAPER))

    @property
    def path(self) -> dict[str, Any]:
        return self.sections["path"]

    @property
    def robot(self) -> dict[str, Any]:
        return self.sections["robot"]

    @property
    def servo(self) -> dict[str, Any]:
        return self.sections["servo"]

    @property
    def fuzzy(self) -> dict[str, Any]:
        return self.sections["fuzzy"]

    @property
    def simulation(self) -> dict[str, Any]:
        return self.sections["simulation"]

    def with_overrides(self, name: str, overrides: dict[str, dict[str, Any]]) -> Preset:
        """A copy with ``overrides`` (section → key → value) applied.

        Parameters
        ----------
        name : str
            The new preset's name.
        overrides : dict of str to dict
            Per section, the keys to replace.

        Returns
        -------
        Preset
        """
        if not isinstance(name, str):
            raise PresetError(f"name = a {type(name).__name__}: allowed a string")
        if not isinstance(overrides, dict):
            raise PresetError(f"overrides = a {type(overrides).__name__}: allowed a dict of sections")
        sections = copy.deepcopy(self.sections)
        for sec, values in overrides.items():
            if not isinstance(values, dict):
                raise PresetError(f"overrides[{sec!r}] = a {type(values).__name__}: allowed a dict of keys")
            if sec not in sections:
                raise PresetError(f"unknown preset section [{sec}]: allowed {sorted(sections)}")
            sections[sec].update(copy.deepcopy(values))
        return Preset(name, sections)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, **copy.deepcopy(self.sections)}


def _adept() -> Preset:
    return Preset("paper").with_overrides(
        "adept", {"path": {"start": [152.5, 0.0, -450.0], "end": [-152.5, 0.0, -450.0]}}
    )


BUILTIN = {"paper": lambda: Preset("paper"), "adept": _adept}

#: Keys each section accepts besides those of the objects it builds, checked on load.
_SIMULATION_KEYS = {"record_step_s", "joints", "hold_s"}
_PATH_KEYS = set(PAPER["path"])


def load(name_or_path: str) -> Preset:
    """A built-in preset by name (``paper``, ``adept``) or a TOML file."""
    if not isinstance(name_or_path, (str, Path)):
        raise PresetError(f"--preset = a {type(name_or_path).__name__}: allowed a preset name or a .toml file path")
    if name_or_path in BUILTIN:
        return BUILTIN[str(name_or_path)]()
    path = Path(name_or_path)
    if path.suffix != ".toml" or not path.is_file():
        raise PresetError(
            f"--preset {name_or_path!r}: not a built-in preset ({', '.join(sorted(BUILTIN))}) "
            "nor an existing .toml file"
        )
    _, data = read_toml("--preset", path)
    base_name = data.pop("base", "paper")
    if not isinstance(base_name, str) or base_name not in BUILTIN:
        raise PresetError(f"{path}: base = {base_name!r}: allowed {sorted(BUILTIN)}")
    for sec, values in data.items():
        if sec not in PAPER:
            raise PresetError(f"{path}: unknown section [{sec}]: allowed {sorted(PAPER)} and 'base'")
        if not isinstance(values, dict):
            raise PresetError(f"{path}: {sec} must be a table [{sec}]")
    for key in data.get("path", {}):
        if key not in _PATH_KEYS:
            raise PresetError(f"{path}: unknown key path.{key}: allowed {sorted(_PATH_KEYS)}")
    for key in data.get("simulation", {}):
        if key not in _SIMULATION_KEYS:
            raise PresetError(f"{path}: unknown key simulation.{key}: allowed {sorted(_SIMULATION_KEYS)}")
    for sec in ("servo", "fuzzy"):
        surface = data.get(sec, {}).get("surface")
        if isinstance(surface, str) and surface.lower().endswith(SURFACE_SUFFIXES) and not Path(surface).is_absolute():
            # A surface file named by a preset is found beside the preset.
            data[sec]["surface"] = str(path.resolve().parent / surface)
    return BUILTIN[base_name]().with_overrides(path.stem, data)
