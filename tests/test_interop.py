"""Every result object: ``pandas.DataFrame(obj.to_dict())`` works, ``to_pandas()`` holds
the same numbers, and the repr is short (shapes and key figures, no arrays)."""

from __future__ import annotations

import pickle
import sys
from typing import Any

import numpy as np
import pytest

import prp3
from prp3 import sweep
from prp3.reproduce import load, run_preset

pd = pytest.importorskip("pandas")


def _objects() -> dict[str, Any]:
    path = prp3.paper.gate_path()
    traj = path.sample(n=301)
    robot = prp3.paper.robot()
    jt = robot.joint_trajectory(traj)
    return {
        "ProfileSample": prp3.Quintic(100.0, 0.2).sample(np.linspace(0, 0.2, 11)),
        "Trajectory": traj,
        "JointTrajectory": jt,
        "ForwardSolutions": robot.forward_solutions(jt.q[:7]),
        "SingularityMeasures": robot.singularity(traj.position[:9]),
        "WorkspaceSlice": robot.workspace_slice("xy", at=-450.0, u_range=(-650, 650), v_range=(-650, 650), n=31),
        "Surface": prp3.paper.fis().surface(15, measure_error=False),
    }


OBJECTS = _objects()


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_to_pandas_and_a_short_repr(name: str) -> None:
    obj = OBJECTS[name]
    df = obj.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) > 0
    if name != "Surface":  # Surface.to_dict gives the parts from_dict rebuilds
        plain = pd.DataFrame(obj.to_dict())
        assert len(plain) == len(df) and set(df.columns) <= set(plain.columns)
    text = repr(obj)
    assert text.startswith(name) and len(text) < 200, text
    assert "array(" not in text and "np.float64" not in text and "\n" not in text
    assert pickle.loads(pickle.dumps(obj)).to_pandas().equals(df)


def test_the_columns_are_the_fields() -> None:
    traj, jt = OBJECTS["Trajectory"], OBJECTS["JointTrajectory"]
    df = traj.to_pandas()
    np.testing.assert_array_equal(df.index.to_numpy(), traj.t)
    np.testing.assert_array_equal(df["z"].to_numpy(), traj.position[:, 2])
    np.testing.assert_array_equal(df["ax"].to_numpy(), traj.acceleration[:, 0])
    j = jt.to_pandas()
    np.testing.assert_array_equal(j["q3_ddot"].to_numpy(), jt.q_ddot[:, 2])
    np.testing.assert_array_equal(j["motor1_angle"].to_numpy(), jt.motor_angle[:, 0])
    assert j.attrs["transmission_deg_per_mm"] == 1.0
    fs = OBJECTS["ForwardSolutions"].to_pandas()
    np.testing.assert_array_equal(fs["other_y"].to_numpy(), OBJECTS["ForwardSolutions"].other[:, 1])
    ws = OBJECTS["WorkspaceSlice"]
    w = ws.to_pandas()
    k = 5 * ws.u.size + 7  # row 5, column 7 of the grid
    assert (w["u"][k], w["v"][k], w["reachable"][k]) == (ws.u[7], ws.v[5], ws.reachable[5, 7])
    s = OBJECTS["Surface"]
    sd = s.to_pandas()
    np.testing.assert_allclose(
        s.evaluate(sd[["x", "y"]].to_numpy()), sd[["output1", "output2"]].to_numpy(), rtol=0, atol=1e-9
    )


def test_a_sweep_result_is_its_csv_table(tmp_path: Any) -> None:
    study = sweep.Study("gate", ("quintic",))
    result = sweep.run(study, [sweep.parse_spread("path.t1=10%")], samples=3, seed=5)
    df = result.to_pandas()
    assert list(df.index) == list(result.samples)
    assert pd.DataFrame(result.to_dict()).shape == (3, len(result.columns()))
    result.to_csv(tmp_path / "r.csv")
    csv = pd.read_csv(tmp_path / "r.csv", index_col="sample")
    np.testing.assert_array_equal(csv.to_numpy(), df.to_numpy())
    assert df.attrs["seed"] == 5
    text = repr(result)
    assert text.startswith("SweepResult(") and len(text) < 200 and "array" not in text


def test_a_reproduce_outcome_is_a_table_of_runs() -> None:
    out = run_preset(load("paper"), legs=(3,), controllers=("pi",))
    df = out.to_pandas()
    assert df.loc[(3, "pi"), "lag_s"] == out.runs[(3, "pi")].metrics["lag_s"]
    assert repr(out) == "Outcome(preset 'paper', 1 runs, 0 failed)"
    assert repr(out.runs[(3, "pi")]).startswith("Run(joint 3, pi, mean error ")


def test_without_pandas_the_error_says_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="Trajectory.to_pandas needs pandas: pip install pandas"):
        OBJECTS["Trajectory"].to_pandas()
