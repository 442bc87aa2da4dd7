"""A user's fuzzy system in the servo (the ``surface`` option) and its tuning
(``mf:``/``rule:`` parameters of :func:`prp3.tune.optimise`): the system's sets checked
against their closed forms, the surface against the paper's, the tuned preset against
the tuned cascade."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import prp3
from prp3.errors import InvalidParameterError
from prp3.reproduce import preset
from prp3.tune.system import SystemParameters

pytest.importorskip("scipy")

QUICK = dict(budget=10, popsize=2, seed=2, record_step_s=5e-4, joints=(3,), progress=False)
PARAMS = {"mf:E:NB:1": (-6.5, -5.5), "mf:EC:ZO:0": (0.5, 1.2), "rule:25:dKp": (1, 7)}


def _leg3(cascade: prp3.Cascade) -> dict[str, float]:
    return cascade.simulate_leg(3, record_step_s=5e-4).metrics()


def test_the_paper_system_as_a_fis_a_surface_or_a_file_runs_as_the_paper_surface(tmp_path: Path) -> None:
    fis = prp3.paper.fis()
    want = _leg3(prp3.paper.cascade("fuzzy-pi"))
    fis.save(tmp_path / "paper.fis")
    side = prp3._core.DEFAULT_SURFACE_SIDE
    table = fis.surface(side, measure_error=False)
    table.save(tmp_path / "paper.npz")
    for given in (fis, table, tmp_path / "paper.fis", str(tmp_path / "paper.npz")):
        c = prp3.paper.cascade("fuzzy-pi", surface=given)  # type: ignore[arg-type]
        assert c.settings["surface"] == "custom"
        np.testing.assert_equal(_leg3(c), want, err_msg=str(given))


def test_a_system_that_is_not_two_by_two_is_refused_by_name() -> None:
    one = prp3.fuzzy.Fis.build(
        [("E", (-1.0, 1.0), [("Z", "trimf", [-1.0, 0.0, 1.0])])],
        [("u", (-1.0, 1.0), [("Z", "trimf", [-1.0, 0.0, 1.0])]), ("v", (-1.0, 1.0), [("Z", "trimf", [-1, 0, 1])])],
        [([1], [1, 1], 1.0, True)],
    )
    with pytest.raises(InvalidParameterError) as info:
        prp3.paper.cascade("fuzzy-pi", surface=one)
    assert info.value.parameter == "surface"
    with pytest.raises(InvalidParameterError) as info:
        prp3.paper.cascade("fuzzy-pi", surface=3)  # type: ignore[arg-type]
    assert info.value.parameter == "surface"


def test_a_membership_parameter_moves_that_set_only() -> None:
    fis = prp3.paper.fis()
    sp = SystemParameters(fis)
    assert sp.value("mf:E:NB:1") == -6.0
    tuned = sp.fis({"mf:E:NB:1": -5.25, "rule:25:dKp": 2.0})
    x = np.linspace(-6.0, 6.0, 97)
    sigma = fis.inputs[0].sets[0].params[0]
    # MATLAB's gaussmf [sigma c], in closed form.
    np.testing.assert_allclose(tuned.membership("E", x)[0], np.exp(-((x + 5.25) ** 2) / (2 * sigma**2)), rtol=1e-12)
    np.testing.assert_array_equal(tuned.membership("E", x)[1:], fis.membership("E", x)[1:])
    np.testing.assert_array_equal(tuned.membership("EC", x), fis.membership("EC", x))
    assert tuned.rules[24][1][0] == 2 and tuned.rules[24][1][1] == fis.rules[24][1][1]
    assert [r for i, r in enumerate(tuned.rules) if i != 24] == [r for i, r in enumerate(fis.rules) if i != 24]


def test_tuning_the_system_is_deterministic_and_its_preset_is_the_tuned_cascade(tmp_path: Path) -> None:
    a = prp3.tune.optimise("fuzzy-pi", PARAMS, threads=1, **QUICK)  # type: ignore[arg-type]
    b = prp3.tune.optimise("fuzzy-pi", PARAMS, threads=2, **QUICK)  # type: ignore[arg-type]
    assert [(e.values, e.cost) for e in a.history] == [(e.values, e.cost) for e in b.history]
    assert a.cost <= a.baseline_cost
    assert all(float(e.values[2]).is_integer() and 1 <= e.values[2] <= 7 for e in a.history)
    assert a.fuzzy_system().inputs[0].sets[0].params[1] == a.best["mf:E:NB:1"]
    path = a.to_preset(tmp_path / "tuned.toml")
    assert (tmp_path / "tuned.fis").is_file() and (tmp_path / "tuned-surface.npz").is_file()
    loaded = preset.load(str(path))
    c = prp3.paper.cascade("fuzzy-pi", **loaded.fuzzy)
    np.testing.assert_equal(_leg3(c), _leg3(a.cascade()))
    with pytest.raises(InvalidParameterError):
        a.to_scenario(tmp_path / "s.toml")


@pytest.mark.parametrize(
    "params, named",
    [
        ({"mf:X:NB:1": (0.0, 1.0)}, "parameters['mf:X:NB:1']"),
        ({"mf:E:QQ:1": (0.0, 1.0)}, "parameters['mf:E:QQ:1']"),
        ({"mf:E:NB:2": (0.0, 1.0)}, "parameters['mf:E:NB:2']"),
        ({"rule:50:dKp": (1.0, 2.0)}, "parameters['rule:50:dKp']"),
        ({"rule:1:dKp": (0.0, 9.0)}, "parameters['rule:1:dKp']"),
        ({"rule:1:E": (1.0, 2.0)}, "parameters['rule:1:E']"),
        ({"mf:E": (1.0, 2.0)}, "parameters['mf:E']"),
        ({"mf:E:NB:1": (2.0, 1.0)}, "parameters['mf:E:NB:1']"),
    ],
)
def test_a_bad_system_parameter_is_named(params: dict[str, tuple[float, float]], named: str) -> None:
    with pytest.raises(InvalidParameterError) as info:
        prp3.tune.optimise("fuzzy-pi", params, budget=1)
    assert info.value.parameter == named


def test_a_one_output_surface_and_bad_tuning_settings_are_named() -> None:
    one = prp3.fuzzy.Fis.build(
        [("E", (-1.0, 1.0), [("Z", "trimf", [-1.0, 0.0, 1.0])]), ("F", (-1.0, 1.0), [("Z", "trimf", [-1, 0, 1])])],
        [("u", (-1.0, 1.0), [("Z", "trimf", [-1.0, 0.0, 1.0])])],
        [([1, 1], [1], 1.0, True)],
    ).surface(11)
    with pytest.raises(InvalidParameterError) as info:
        prp3.paper.cascade("fuzzy-pi", surface=one)
    assert info.value.parameter == "surface"
    for kwargs, named in (({"surface_side": 1}, "surface_side"), ({"fuzzy_system": "x.fis"}, "fuzzy_system")):
        with pytest.raises(InvalidParameterError) as info:
            prp3.tune.optimise("fuzzy-pi", {"mf:E:NB:1": (-7.0, -5.0)}, budget=1, **kwargs)  # type: ignore[arg-type]
        assert info.value.parameter == named


def test_system_parameters_need_a_fuzzy_pi() -> None:
    with pytest.raises(InvalidParameterError) as info:
        prp3.tune.optimise("pi", {"mf:E:NB:1": (-7.0, -5.0)}, budget=1)
    assert info.value.parameter == "parameters"


def test_prp3_tune_takes_system_parameters_and_a_fuzzy_file(tmp_path: Path) -> None:
    prp3.paper.fis().save(tmp_path / "mine.fis")
    cmd = [sys.executable, "-m", "prp3", "tune", "--controller", "fuzzy-pi", "--param", "mf:E:ZO:1=-0.5:0.5"]
    cmd += ["--fuzzy-system", str(tmp_path / "mine.fis"), "--budget", "6", "--record-step", "5e-4"]
    done = subprocess.run(
        [*cmd, "--no-plots", "--quiet", "--out", str(tmp_path / "out")], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    files = {p.name for p in (tmp_path / "out").iterdir()}
    assert {"tuned.toml", "tuned.fis", "tuned-surface.npz", "history.csv", "summary.json"} <= files
    assert "tuned-scenario.toml" not in files
    bad = subprocess.run([*cmd[:-4], "--param", "mf:E:ZZ:1=0:1", "--budget", "1"], capture_output=True, text=True)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "ZZ" in bad.stderr
