"""Tuning a fuzzy PI's own system, as MATLAB's ``tunefis`` does: the parameters of its
membership functions and the consequents of its rules, named

- ``mf:VARIABLE:SET:K``: parameter K (from 0, in MATLAB's order) of set SET of the input
  or output VARIABLE, e.g. ``mf:E:NB:1`` (the centre of the paper's gaussian NB of E);
- ``rule:N:OUTPUT``: the consequent of rule N (from 1) for OUTPUT, a set number from 1
  (rounded: DE searches these as integers).

Each candidate's system is tabulated on a coarse surface (no cache) that the cascade's
``surface`` option then takes. How and why: ``docs/tuning.md``."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .._arrays import _invalid
from ..fuzzy import Fis, Surface, _fis_from_parts
from ..servo import _check_schedule_system

__all__ = ["SystemParameters", "is_system_parameter"]

# Where `Fis._parts()` holds the inputs, the outputs and the rules (outputs follow inputs).
_INPUTS, _OUTPUTS, _RULES = 7, 8, 9

#: Grid points per input of a candidate's surface: a coarse table, since every
#: candidate builds its own (the paper's default is 1101).
SURFACE_SIDE = 201


def is_system_parameter(name: str) -> bool:
    """Whether ``name`` names a membership parameter or a rule consequent."""
    return str(name).startswith(("mf:", "rule:"))


def _variables(parts: tuple[Any, ...]) -> dict[str, tuple[int, int]]:
    """Variable name → (0 for inputs / 1 for outputs, index)."""
    out = {}
    for side, vs in ((0, parts[_INPUTS]), (1, parts[_OUTPUTS])):
        for i, v in enumerate(vs):
            out[str(v[0])] = (side, i)
    return out


@dataclass(frozen=True)
class _Slot:
    """Where a parameter lives in the system's parts."""

    kind: str  # "mf" or "rule"
    side: int
    variable: int
    item: int  # set index (mf) or rule index (rule)
    k: int  # parameter index (mf) or output index (rule)


class SystemParameters:
    """The tunable numbers of a two-input, two-output fuzzy system.

    Parameters
    ----------
    system : Fis
        The system the candidates start from.
    side : int
        Grid points per input of each candidate's lookup surface.
    """

    def __init__(self, system: Fis, side: int = SURFACE_SIDE) -> None:
        if not isinstance(system, Fis):
            raise _invalid("fuzzy_system", type(system).__name__, "a prp3.fuzzy.Fis")
        _check_schedule_system("fuzzy_system", system)
        self.system, self.side = system, int(side)
        self._parts = system._parts()
        self._names = _variables(self._parts)

    def _slot(self, name: str) -> _Slot:
        bits = str(name).split(":")
        where = f"parameters[{name!r}]"
        if bits[0] == "mf" and len(bits) == 4:
            return self._mf_slot(where, *bits[1:])
        if bits[0] == "rule" and len(bits) == 3:
            return self._rule_slot(where, *bits[1:])
        raise _invalid(where, repr(name), "'mf:VARIABLE:SET:K' or 'rule:N:OUTPUT'")

    def _mf_slot(self, where: str, variable: str, set_name: str, k: str) -> _Slot:
        if variable not in self._names:
            raise _invalid(where, repr(variable), f"a variable of the system ({', '.join(self._names)})")
        side, i = self._names[variable]
        sets = self._parts[_INPUTS + side][i][2]
        names = [str(s[0]) for s in sets]
        if set_name not in names:
            raise _invalid(where, repr(set_name), f"a set of {variable} ({', '.join(names)})")
        j = names.index(set_name)
        n = len(sets[j][2])
        if not k.isdigit() or int(k) >= n:
            raise _invalid(where, repr(k), f"a parameter index of {set_name} ({sets[j][1]}): 0 to {n - 1}")
        return _Slot("mf", side, i, j, int(k))

    def _rule_slot(self, where: str, number: str, output: str) -> _Slot:
        rules = self._parts[_RULES]
        if not number.isdigit() or not 1 <= int(number) <= len(rules):
            raise _invalid(where, repr(number), f"a rule number from 1 to {len(rules)}")
        if self._names.get(output, (0, 0))[0] != 1:
            outs = [str(v[0]) for v in self._parts[_OUTPUTS]]
            raise _invalid(where, repr(output), f"an output of the system ({', '.join(outs)})")
        return _Slot("rule", 1, self._names[output][1], int(number) - 1, self._names[output][1])

    def sets_of(self, name: str) -> int:
        """The number of sets a rule parameter chooses among (0 for any other)."""
        if not is_system_parameter(name):
            return 0
        s = self._slot(name)
        return len(self._parts[_OUTPUTS][s.variable][2]) if s.kind == "rule" else 0

    def check(self, name: str, bounds: tuple[float, float]) -> None:
        """An error unless ``name`` is a parameter of the system and, for a rule, the
        bounds are set numbers of its output."""
        n = self.sets_of(name)
        if n and not (1 <= bounds[0] and bounds[1] <= n):
            raise _invalid(f"parameters[{name!r}]", f"({bounds[0]}, {bounds[1]})", f"set numbers within [1, {n}]")

    def value(self, name: str) -> float:
        """The parameter's value in the starting system."""
        s = self._slot(name)
        if s.kind == "rule":
            return float(self._parts[_RULES][s.item][1][s.k])
        return float(self._parts[_INPUTS + s.side][s.variable][2][s.item][2][s.k])

    def fis(self, values: Mapping[str, float]) -> Fis:
        """The starting system with ``values`` (name → value) set.

        Raises
        ------
        InvalidParameterError
            When the sets they make do not validate (e.g. a triangle's feet crossed).
        """
        parts = list(self._parts)
        variables = [[(v[0], v[1], [list(st) for st in v[2]]) for v in parts[_INPUTS + s]] for s in (0, 1)]
        rules = [list(r) for r in parts[_RULES]]
        for name, v in values.items():
            s = self._slot(name)
            if s.kind == "rule":
                consequent = list(rules[s.item][1])
                consequent[s.k] = int(round(v))
                rules[s.item][1] = consequent
            else:
                params = list(variables[s.side][s.variable][2][s.item][2])
                params[s.k] = float(v)
                variables[s.side][s.variable][2][s.item][2] = params
        frozen = ([(n, r, [tuple(st) for st in sets]) for n, r, sets in vs] for vs in variables)
        parts[_INPUTS], parts[_OUTPUTS] = frozen
        parts[_RULES] = [tuple(r) for r in rules]
        return _fis_from_parts(tuple(parts))

    def surface(self, values: Mapping[str, float]) -> Surface:
        """The lookup surface of :meth:`fis` (see :meth:`tabulate`)."""
        return self.tabulate(self.fis(values))

    def tabulate(self, system: Fis) -> Surface:
        """``system``'s lookup surface as candidates get it: ``side`` points per input,
        uncached."""
        return system.surface(self.side, measure_error=False, cache=False)
