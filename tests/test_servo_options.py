"""The cascade's options table is the one source: the typed stub, the generated docs and
the runtime agree with it, and every option is parsed and range-checked by it."""

from __future__ import annotations

import math
import os
import typing
import warnings
from pathlib import Path

import numpy as np
import pytest

import prp3
import prp3.errors
import prp3.servo
from prp3 import _cascade_options
from prp3.errors import InvalidParameterError

ROOT = Path(__file__).resolve().parent.parent
OPTIONS = prp3.servo.OPTIONS
PRESETS = {key.split("/")[0] for o in OPTIONS for key in o["defaults"]}


def test_the_typed_options_file_is_generated_from_the_table() -> None:
    # scripts/gen-cascade-options writes it; a stale file means the table changed.
    text = (ROOT / "python" / "prp3" / "_cascade_options.py").read_text(encoding="utf-8")
    assert text == prp3.servo.typed_dict_source()


def test_the_typed_dict_has_every_option_alias_and_choice() -> None:
    hints = typing.get_type_hints(_cascade_options.CascadeOptions)
    names = {o["name"] for o in OPTIONS} | {a for o in OPTIONS for a in o["aliases"]}
    assert set(hints) == names | set(prp3.servo.EXTRAS)
    for o in OPTIONS:
        if o["kind"] == "choice":
            assert set(typing.get_args(hints[o["name"]])) == set(o["choices"]), o["name"]
        if o["kind"] == "surface":
            # The names, or a user's system: a Fis, a Surface or a file.
            literal, *others = typing.get_args(hints[o["name"]])
            assert set(typing.get_args(literal)) == set(o["choices"]), o["name"]
            assert {typing.get_origin(t) or t for t in others} == {prp3.fuzzy.Fis, prp3.fuzzy.Surface, os.PathLike}


@pytest.mark.parametrize("func", [prp3.servo.Cascade, prp3.paper.cascade, prp3.paper.digital_drive])
def test_the_docs_list_every_option_with_its_range_and_unit(func: typing.Any) -> None:
    doc = func.__doc__ or ""
    for o in OPTIONS:
        line = next((ln for ln in doc.splitlines() if ln.strip().startswith(f"{o['name']} : ")), None)
        assert line is not None, f"{o['name']} is not documented on {func.__name__}"
        body = doc[doc.index(line) :].split("\n", 2)[1]
        assert f"Allowed: {o['allowed']}." in body, o["name"]
        if o["unit"]:
            assert o["unit"] in body, o["name"]


@pytest.mark.parametrize("preset", sorted(PRESETS))
@pytest.mark.parametrize("controller", ["pi", "fuzzy-pi"])
def test_a_cascade_takes_the_tables_defaults(preset: str, controller: str) -> None:
    settings = prp3.servo.Cascade(controller, preset=preset).settings
    for o in OPTIONS:
        want, got = o["defaults"][f"{preset}/{controller}"], settings[o["name"]]
        if isinstance(want, float) and math.isnan(want):
            assert math.isnan(got), o["name"]
        else:
            assert np.array_equal(np.asarray(got, dtype=object), np.asarray(want, dtype=object)), o["name"]


def test_an_unknown_option_is_named_with_the_closest_valid_one() -> None:
    with pytest.raises(InvalidParameterError) as info:
        prp3.paper.cascade("pi", speed_pk=40.0)
    assert info.value.parameter == "speed_pk"
    assert '"speed_kp"' in str(info.value)


def test_a_deprecated_name_warns_at_the_callers_line_and_means_the_new_one() -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        old = prp3.paper.cascade("pi", step=2e-6)
    (w,) = [w for w in caught if issubclass(w.category, DeprecationWarning)]
    assert Path(w.filename).resolve() == Path(__file__).resolve()
    assert "'step_s'" in str(w.message)
    assert old.settings == prp3.paper.cascade("pi", step_s=2e-6).settings
    with pytest.raises(InvalidParameterError) as info:
        prp3.paper.cascade("pi", step=2e-6, step_s=1e-6)
    assert info.value.parameter == "step"


def _outside(o: dict[str, typing.Any]) -> list[object]:
    """Values the table's range or kind refuses."""
    bad: list[object] = [float("nan")] if o["kind"] in ("real", "optional-real") else []
    if o["range"] is not None:
        lo, hi, lo_in, hi_in = o["range"]
        if math.isfinite(lo):
            bad.append(lo if not lo_in else lo - 1.0)
        if math.isfinite(hi):
            bad.append(hi if not hi_in else hi + 1.0)
    if o["kind"] in ("choice", "surface"):
        bad.append("no-such-choice")
    if o["kind"] in ("count", "seed"):
        bad += [-1, 2.5, "3"]
    if o["kind"] == "flag":
        bad.append("yes")
    return bad


@pytest.mark.parametrize("option", OPTIONS, ids=[o["name"] for o in OPTIONS])
def test_every_option_refuses_a_value_outside_its_range_by_name(option: dict[str, typing.Any]) -> None:
    for value in _outside(option):
        with pytest.raises((InvalidParameterError, TypeError)) as info:
            prp3.paper.cascade("fuzzy-pi", **{option["name"]: value})
        message = str(info.value)
        assert option["name"] in message, (value, message)


def test_every_prp3_error_class_derives_from_prp3error() -> None:
    from prp3.reproduce.output import OutputError
    from prp3.reproduce.preset import PresetError

    for cls in (OutputError, PresetError):
        assert issubclass(cls, prp3.errors.Prp3Error) and issubclass(cls, ValueError), cls


def test_a_panic_in_the_core_is_an_internal_error_not_a_crash() -> None:
    with pytest.raises(prp3.errors.InternalError) as info:
        prp3._core._panic_inside_run("a broken invariant")
    assert "a broken invariant" in str(info.value) and "please report" in str(info.value)
    assert isinstance(info.value, prp3.errors.Prp3Error)
