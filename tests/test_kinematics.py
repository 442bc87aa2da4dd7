"""Kinematics: against independent numpy/scipy implementations, finite differences,
hypothesis properties, the paper's numbers, and bad input."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares

import prp3

R_RAIL = 275.0 / math.sqrt(3.0)
ANGLES = np.radians([120.0, 240.0, 0.0])


def ik_numpy(p: np.ndarray) -> np.ndarray:
    """The paper robot's IK written from the geometry: rail foot R(cos, sin), platform joint
    p + r(cos, sin), carriage above at distance 500 mm."""
    foot = R_RAIL * np.c_[np.cos(ANGLES), np.sin(ANGLES)]
    joint = p[:, None, :2] + 38.0 * np.c_[np.cos(ANGLES), np.sin(ANGLES)][None]
    d2 = ((foot[None] - joint) ** 2).sum(-1)
    return p[:, 2:3] + np.sqrt(500.0**2 - d2)


def fk_scipy(q: np.ndarray, guess: np.ndarray) -> np.ndarray:
    """FK by least squares on the three sphere equations, from a guess."""
    foot = (R_RAIL - 38.0) * np.c_[np.cos(ANGLES), np.sin(ANGLES)]

    def res(p: np.ndarray) -> np.ndarray:
        return np.sqrt(((foot - p[:2]) ** 2).sum(1) + (q - p[2]) ** 2) - 500.0

    return least_squares(res, guess, xtol=1e-15, ftol=1e-15, gtol=1e-15).x


def planar_constraints(robot: prp3.PlanarPRP3, pose: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Residual of 'slider i lies on slot i', from the parameters alone (mm)."""
    par = robot.params
    a = np.asarray(par["rail_points"])
    d = np.c_[np.cos(np.radians(par["rail_angles_deg"])), np.sin(np.radians(par["rail_angles_deg"]))]
    b = np.asarray(par["slot_points"])
    e = np.c_[np.cos(np.radians(par["slot_angles_deg"])), np.sin(np.radians(par["slot_angles_deg"]))]
    c, s = math.cos(math.radians(pose[2])), math.sin(math.radians(pose[2]))
    rot = np.array([[c, -s], [s, c]])
    slider = a + q[:, None] * d
    rel = slider - pose[:2] - b @ rot.T
    er = e @ rot.T
    return rel[:, 0] * er[:, 1] - rel[:, 1] * er[:, 0]


def test_paper_point_and_public_names() -> None:
    robot = prp3.paper.robot()
    q = robot.inverse([305.0, 0.0, -450.0])
    np.testing.assert_allclose(q, [-125.1, -125.1, 14.8], atol=0.05)  # paper-notes §2
    np.testing.assert_allclose(q, ik_numpy(np.array([[305.0, 0.0, -450.0]]))[0], atol=1e-10)
    assert q.shape == (3,)
    assert robot.inverse(np.zeros((4, 3)) + [0, 0, -450]).shape == (4, 3)
    assert robot.jacobian(np.zeros((5, 3))).shape == (5, 3, 3)
    assert robot.forward(q).shape == (3,)
    assert robot.transmission_deg_per_mm == 1.0
    assert robot.pose_labels == ("x (mm)", "y (mm)", "z (mm)")


@given(st.floats(-350, 350), st.floats(-350, 350), st.floats(-800, 100))
@settings(max_examples=300, deadline=None)
def test_spatial_round_trip_against_numpy_and_scipy(x: float, y: float, z: float) -> None:
    robot = prp3.paper.robot()
    p = np.array([[x, y, z]])
    foot = (R_RAIL - 38.0) * np.c_[np.cos(ANGLES), np.sin(ANGLES)]
    assume(np.all(((foot - p[0, :2]) ** 2).sum(1) < 490.0**2))
    q = robot.inverse(p)
    np.testing.assert_allclose(q, ik_numpy(p), atol=1e-9)
    back = robot.forward(q)
    np.testing.assert_allclose(back, p, atol=1e-9)
    ref = fk_scipy(q[0], p[0] + [3.0, -2.0, 5.0])
    np.testing.assert_allclose(back[0], ref, atol=1e-6)


@given(st.floats(-120, 120), st.floats(-120, 120), st.floats(-100, 40))
@settings(max_examples=300, deadline=None)
def test_planar_round_trip_and_both_modes(x: float, y: float, phi: float) -> None:
    robot = prp3.paper.planar_robot()
    pose = np.array([x, y, phi])
    s = robot.singularity(pose)
    assume(s.serial > 0.05 and s.parallel > 0.02)
    q = robot.inverse(pose)
    assert np.abs(planar_constraints(robot, pose, q)).max() < 1e-9
    sol = robot.forward_solutions(q)
    np.testing.assert_allclose(sol.assembled[:2], pose[:2], atol=1e-9)
    assert abs(sol.assembled[2] - phi) < 1e-9
    # The other mode satisfies the same slot constraints, with the other det J_x sign.
    assert np.abs(planar_constraints(robot, sol.other, q)).max() < 1e-7
    assert robot.singularity(sol.other).parallel < 0


def test_jacobians_against_finite_differences() -> None:
    rng = np.random.default_rng(3)
    for robot, poses in [
        (prp3.paper.robot(), rng.uniform([-250, -250, -700], [250, 250, 0], (40, 3))),
        (prp3.paper.planar_robot(), rng.uniform([-80, -80, -60], [80, 80, 30], (40, 3))),
    ]:
        jac = robot.jacobian(poses)
        h = 1e-5
        for c in range(3):
            dp = np.zeros(3)
            dp[c] = h
            fd = (robot.inverse(poses + dp) - robot.inverse(poses - dp)) / (2 * h)
            np.testing.assert_allclose(jac[:, :, c], fd, rtol=1e-6, atol=1e-7)
    # Condition numbers against numpy's (the spatial Jacobian is dimensionless).
    robot = prp3.paper.robot()
    poses = rng.uniform([-250, -250, -700], [250, 250, 0], (40, 3))
    np.testing.assert_allclose(robot.condition(poses), np.linalg.cond(robot.jacobian(poses)), rtol=1e-10)


def test_planar_condition_uses_the_length_scale() -> None:
    robot = prp3.paper.planar_robot()
    pose = np.array([[10.0, -20.0, 15.0]])
    j = robot.jacobian(pose)[0].copy()
    j[:, 2] *= 180.0 / math.pi / 125.0  # per deg → per (rad × ℓ)
    assert robot.condition(pose)[0] == pytest.approx(np.linalg.cond(j), rel=1e-10)


def test_joint_rates_along_the_paper_path_against_finite_differences() -> None:
    robot = prp3.paper.robot()
    path = prp3.paper.gate_path()
    t = np.linspace(0.002, 0.298, 400)
    jt = robot.joint_trajectory(path.sample(t))
    h = 1e-6
    qp = robot.inverse(path.sample(t + h).position)
    qm = robot.inverse(path.sample(t - h).position)
    np.testing.assert_allclose(jt.q_dot, (qp - qm) / (2 * h), rtol=1e-6, atol=1e-3)
    hv = 1e-5
    qdp = robot.joint_trajectory(path.sample(t + hv)).q_dot
    qdm = robot.joint_trajectory(path.sample(t - hv)).q_dot
    np.testing.assert_allclose(jt.q_ddot, (qdp - qdm) / (2 * hv), rtol=1e-5, atol=1.0)
    # q1 ≡ q2 on y = 0: the mirror legs.
    np.testing.assert_allclose(jt.q[:, 0], jt.q[:, 1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(jt.q_ddot[:, 0], jt.q_ddot[:, 1], rtol=1e-12, atol=1e-6)
    # paper-notes §2: strokes ≈ 189 mm (legs 1, 2) and ≈ 263 mm (leg 3).
    full = robot.joint_trajectory(path.sample(n=3001))
    stroke = np.ptp(full.q, axis=0)
    np.testing.assert_allclose(stroke, [189, 189, 263], atol=1.0)
    assert jt.t is not None and len(jt) == 400


def test_planar_rates_against_finite_differences() -> None:
    robot = prp3.paper.planar_robot()
    t = np.linspace(0.0, 1.0, 201)
    # A smooth pose curve with its exact derivatives: x, y mm, φ deg.
    pose = np.c_[40 * np.sin(3 * t), 30 * np.cos(2 * t), 20 * np.sin(t)]
    vel = np.c_[120 * np.cos(3 * t), -60 * np.sin(2 * t), 20 * np.cos(t)]
    acc = np.c_[-360 * np.sin(3 * t), -120 * np.cos(2 * t), -20 * np.sin(t)]
    jt = robot.joint_rates(pose, vel, acc, t=t)
    h = 1e-5

    def q_at(tt: np.ndarray) -> np.ndarray:
        return robot.inverse(np.c_[40 * np.sin(3 * tt), 30 * np.cos(2 * tt), 20 * np.sin(tt)])

    fd_v = (q_at(t + h) - q_at(t - h)) / (2 * h)
    fd_a = (q_at(t + 1e-3) - 2 * q_at(t) + q_at(t - 1e-3)) / 1e-6
    np.testing.assert_allclose(jt.q_dot, fd_v, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(jt.q_ddot, fd_a, rtol=1e-4, atol=1e-2)


def test_transmission_is_named_and_applied_once() -> None:
    robot = prp3.SpatialPRP3(transmission_deg_per_mm=2.0)
    jt = robot.joint_trajectory(prp3.paper.gate_path().sample(n=11))
    assert jt.transmission_deg_per_mm == 2.0
    np.testing.assert_array_equal(jt.motor_angle, 2.0 * jt.q)
    np.testing.assert_array_equal(jt.motor_acceleration, 2.0 * jt.q_ddot)
    d = jt.to_dict()
    np.testing.assert_array_equal(d["motor3_angle"], 2.0 * jt.q[:, 2])
    # The joint values do not depend on the factor.
    np.testing.assert_array_equal(jt.q, prp3.paper.robot().joint_trajectory(prp3.paper.gate_path().sample(n=11)).q)


def test_singularity_measures_where_the_closed_forms_say() -> None:
    robot = prp3.paper.robot()
    # Leg 3's link is horizontal 500 mm from its foot at x = R − r on y = 0.
    x_sing = R_RAIL - 38.0 - 500.0
    s = robot.singularity([x_sing + 1e-6, 0.0, 0.0])
    assert s.serial < 1e-4
    with pytest.raises(prp3.UnreachablePoseError) as info:
        robot.inverse([x_sing - 0.5, 0.0, 0.0])
    assert info.value.leg == 3 and info.value.excess == pytest.approx(0.5, abs=1e-9)
    planar = prp3.paper.planar_robot()
    assert planar.singularity([0.0, 0.0, 60.0 - 1e-7]).serial < 1e-8
    with pytest.raises(prp3.UnreachablePoseError):
        planar.inverse([0.0, 0.0, -120.0])


def test_unreachable_path_names_leg_index_time_and_excess() -> None:
    robot = prp3.paper.robot()
    path = prp3.GatePath([305, 0, -450], [1005, 0, -450])
    traj = path.sample(n=401)
    with pytest.raises(prp3.UnreachablePoseError) as info:
        robot.joint_trajectory(traj)
    e = info.value
    assert e.leg in (1, 2)
    assert 0 < e.index < 401
    assert e.time == pytest.approx(traj.t[e.index])
    assert e.excess > 0 and "leg" in str(e) and "t =" in str(e)
    # The sample just before is reachable.
    robot.inverse(traj.position[e.index - 1])
    # Stroke limits.
    lim = prp3.SpatialPRP3(stroke=[(-200, 0), (-200, 0), (-200, 10)])
    with pytest.raises(prp3.UnreachablePoseError) as info:
        lim.inverse([[0, 0, -500], [305, 0, -450]])
    assert info.value.leg == 3 and info.value.index == 1
    assert info.value.excess == pytest.approx(robot.inverse([305, 0, -450])[2] - 10)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"link_length": 0.0}, "link_length"),
        ({"link_length": float("nan")}, "link_length"),
        ({"link_length": 100.0}, "link_length"),
        ({"rail_radius": -1.0}, "rail_radius"),
        ({"platform_radius": 500.0}, "platform_radius"),
        ({"leg_angles_deg": (0, 0, 90)}, "leg_angles_deg"),
        ({"branch": "sideways"}, "branch"),
        ({"transmission_deg_per_mm": 0.0}, "transmission (deg_per_mm)"),
        ({"stroke": (5, 1)}, "stroke[0] (leg 1)"),
        ({"min_serial": 1.5}, "min_serial"),
    ],
)
def test_bad_geometry_raises_value_error_naming_the_parameter(kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError) as info:
        prp3.SpatialPRP3(**kwargs)
    assert isinstance(info.value, prp3.InvalidParameterError)
    assert info.value.parameter == name


def test_bad_arrays_raise_value_errors() -> None:
    robot = prp3.paper.robot()
    with pytest.raises(prp3.InvalidParameterError) as info:
        robot.inverse([[0, 0, -450], [0, np.nan, -450]])
    assert info.value.parameter == "position[1][1]"  # the argument the user typed
    with pytest.raises(ValueError):
        robot.inverse(np.zeros((3, 4)))
    with pytest.raises(prp3.InvalidParameterError) as info:
        robot.forward([0.0, 0.0, 3000.0])
    assert info.value.parameter == "q[0]"  # row 0 of the request
    with pytest.raises(ValueError):
        robot.workspace_slice(plane="xq")


def test_pickle_and_equality() -> None:
    cases = [
        (prp3.paper.robot(), [1.0, 2.0, -400.0]),
        (prp3.SpatialPRP3(stroke=(-300, 300), min_serial=0.1), [1.0, 2.0, -400.0]),
        (prp3.paper.planar_robot(), [1.0, 2.0, -3.0]),
    ]
    for robot, pose in cases:
        back = pickle.loads(pickle.dumps(robot))
        assert back == robot and type(back) is type(robot)
        np.testing.assert_array_equal(back.inverse(pose), robot.inverse(pose))
    jt = prp3.paper.robot().joint_trajectory(prp3.paper.gate_path().sample(n=5))
    back = pickle.loads(pickle.dumps(jt))
    np.testing.assert_array_equal(back.q, jt.q)
    ws = prp3.paper.robot().workspace_slice(n=5)
    assert pickle.loads(pickle.dumps(ws)).reachable.shape == (5, 5)


def test_workspace_slice_matches_single_calls() -> None:
    robot = prp3.paper.robot()
    ws = robot.workspace_slice("xz", at=0.0, n=31)
    assert ws.axes == ("x (mm)", "z (mm)") and ws.fixed == ("y (mm)", 0.0)
    i, j = 10, 17
    p = [ws.u[j], 0.0, ws.v[i]]
    assert ws.reachable[i, j]
    assert ws.condition[i, j] == pytest.approx(robot.condition(p), rel=1e-14)
    # Reach is independent of z for this robot (vertical rails, no stroke limit), and
    # x is reachable on y = 0 exactly where every leg's horizontal distance is < 500 mm.
    assert (ws.reachable == ws.reachable[:1]).all()
    with np.errstate(invalid="ignore"):
        ref = ik_numpy(np.c_[ws.u, 0 * ws.u, 0 * ws.u - 450])
    np.testing.assert_array_equal(ws.reachable[0], np.isfinite(ref).all(1))
    assert 0 < ws.reachable[0].sum() < 31
    planar = prp3.paper.planar_robot().workspace_slice("xy", at=10.0, u_range=(-100, 100), v_range=(-100, 100), n=11)
    assert planar.fixed == ("phi (deg)", 10.0)


def test_constraint_jacobians_compose_the_jacobian_and_flag_singularities() -> None:
    rng = np.random.default_rng(5)
    for robot, poses in [
        (prp3.paper.robot(), rng.uniform([-250, -250, -700], [250, 250, 0], (20, 3))),
        (prp3.paper.planar_robot(), rng.uniform([-80, -80, -60], [80, 80, 30], (20, 3))),
    ]:
        jx, jq = robot.constraint_jacobians(poses)
        np.testing.assert_allclose(jx / jq[:, :, None], robot.jacobian(poses), rtol=1e-13)
    planar = prp3.paper.planar_robot()
    s = planar.singularity([[0.0, 0.0, 60.0 - 1e-9], [0.0, 0.0, 0.0]])
    np.testing.assert_array_equal(s.serial_singular(), [True, False])
    # There the sliders run off along their rails and the constraint lines' moments blow
    # up: the preset's parallel measure vanishes too (as serial², see the Rust tests).
    np.testing.assert_array_equal(s.parallel_singular(), [True, False])
    # Spatial: J_q's entry is the link's vertical extent q_i − z.
    robot = prp3.paper.robot()
    p = np.array([100.0, -50.0, -450.0])
    np.testing.assert_allclose(robot.constraint_jacobians(p)[1], robot.inverse(p) - p[2], rtol=1e-14)


def test_large_batches_name_the_global_row() -> None:
    robot = prp3.paper.robot()
    p = np.tile([0.0, 0.0, -450.0], (200_000, 1))
    p[150_001, 1] = np.inf
    with pytest.raises(prp3.InvalidParameterError) as info:
        robot.inverse(p)
    assert info.value.parameter == "position[150001][1]"
    p[150_001, 1] = 900.0
    with pytest.raises(prp3.UnreachablePoseError) as err:
        robot.joint_rates(p, 0 * p, 0 * p, t=np.arange(200_000) * 1e-6)
    assert err.value.index == 150_001 and err.value.time == pytest.approx(0.150001)
