"""Tests of the regressor and base-parameter bindings: identities against the dynamics, base-parameter
structure on the Panda, an independent column-by-column check against Orocos KDL (PyKDL), error paths.

Layout (docs/notation.md): n x 10n, column 10 i + l is parameter l of W_{i+1} = [m, mc, J_xx, J_yy, J_zz,
J_xy, J_xz, J_yz] (frame i+1, about its origin); friction [f_v; f_c; f_o].
"""
import math
import pathlib

import numpy as np
import pytest
import yaml

import rclrc

PANDA_YAML = pathlib.Path(__file__).resolve().parents[2] / "models" / "panda.yaml"
N_STATES = 4


@pytest.fixture(scope="module")
def robot():
    return rclrc.Robot.panda()


def random_states(robot, seed, n=N_STATES):
    """Fixed-seed (q, qd, zeta, zetad); q inside the position limits, zeta != qd (control-law case)."""
    rng = np.random.default_rng(seed)
    lim = robot.limits
    for _ in range(n):
        q = rng.uniform(lim["q_min"], lim["q_max"])
        yield q, rng.uniform(-2, 2, robot.dof), rng.uniform(-2, 2, robot.dof), rng.uniform(-5, 5, robot.dof)


def assert_close(a, b, tol=1e-10):
    """|a - b| <= tol (1 + |b|) entry-wise."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    err = np.max(np.abs(a - b) / (1.0 + np.abs(b)))
    assert err <= tol, f"max scaled error {err:.3e} > {tol:.1e}"


# ---------------------------------------------------------------------------------------------------------------
# Identities against the dynamics


def test_slotine_li_regressor_times_parameters_is_rnea(robot):
    W = robot.parameters()
    for q, qd, zeta, zetad in random_states(robot, 1):
        Y = robot.regressor(q, qd, zeta, zetad)
        assert Y.shape == (7, 70)
        assert_close(Y @ W, robot.rnea(q, qd, zeta, zetad))
        # zeta = qd: rigid-body inverse dynamics without friction
        assert_close(robot.regressor(q, qd, qd, zetad) @ W, robot.rnea(q, qd, qd, zetad))


def test_momentum_regressor_is_mass_times_velocity(robot):
    W = robot.parameters()
    for q, qd, _, _ in random_states(robot, 2):
        Y1 = robot.momentum_regressor(q, qd)
        assert Y1.shape == (7, 70)
        assert_close(Y1 @ W, robot.mass_matrix(q) @ qd)


def test_coriolis_transpose_regressor(robot):
    W = robot.parameters()
    for q, qd, _, _ in random_states(robot, 3):
        Y2 = robot.coriolis_transpose_regressor(q, qd)
        assert Y2.shape == (7, 70)
        assert_close(Y2 @ W, robot.coriolis_matrix(q, qd).T @ qd)


def test_gravity_regressor(robot):
    W = robot.parameters()
    for q, _, _, _ in random_states(robot, 4):
        YG = robot.gravity_regressor(q)
        assert YG.shape == (7, 70)
        assert_close(YG @ W, robot.gravity_torque(q))
        # Phi(q, 0, 0, 0) = Phi_G(q)
        z = np.zeros(7)
        assert_close(robot.regressor(q, z, z, z), YG, 1e-12)


def test_friction_regressor(robot):
    F = robot.friction_parameters()
    for _, qd, _, _ in random_states(robot, 5):
        Yf = robot.friction_regressor(qd)
        assert Yf.shape == (7, 21)
        assert_close(Yf @ F, robot.friction_torque(qd), 1e-12)
        assert_close(Yf[:, :7], np.diag(qd), 0)
        assert_close(Yf[:, 14:], np.eye(7), 0)


def test_regressors_are_upper_block_triangular(robot):
    """Torque k depends only on links i >= k: columns of link i vanish in rows k > i."""
    q, qd, zeta, zetad = next(random_states(robot, 6))
    for Y in (robot.regressor(q, qd, zeta, zetad), robot.momentum_regressor(q, qd),
              robot.coriolis_transpose_regressor(q, qd), robot.gravity_regressor(q)):
        for i in range(7):
            assert np.all(Y[i + 1 :, 10 * i : 10 * i + 10] == 0.0)


# ---------------------------------------------------------------------------------------------------------------
# Base parameters


@pytest.fixture(scope="module")
def base(robot):
    return robot.base_parameters()


def test_panda_base_parameters_structure(base):
    assert base.m == 43
    assert base.method == "rpna"
    assert base.P_m.shape == (70, 43) and base.P_p.shape == (43, 70) and base.Z.shape == (70, 27)
    assert len(base.names) == 43 and len(base.selected) == 43
    assert base.names[0] == "J1zz + J2yy"
    assert list(base.selected) == sorted(base.selected)
    assert_close(base.P_p @ base.P_m, np.eye(43), 1e-12)
    assert_close(base.P_p @ base.Z, np.zeros((43, 27)), 1e-12)
    assert_close(base.P_m, np.eye(70)[:, base.selected], 0)
    assert "43" in repr(base)


def test_regressor_is_reproduced_by_base_parameters(robot, base):
    """Phi Z = 0, hence Phi P_m P_p = Phi and Phi W = (Phi P_m)(P_p W)."""
    W = robot.parameters()
    Wb = base.project(W)
    assert_close(Wb, base.P_p @ W, 1e-16)  # one product in two libraries: within a rounding (FMA, native build)
    for q, qd, zeta, zetad in random_states(robot, 7):
        Y = robot.regressor(q, qd, zeta, zetad)
        assert_close(Y @ base.P_m @ base.P_p, Y, 1e-9)
        assert_close(Y[:, base.selected] @ Wb, robot.rnea(q, qd, zeta, zetad), 1e-9)
        Y1 = robot.momentum_regressor(q, qd)
        assert_close(Y1 @ base.P_m @ base.P_p, Y1, 1e-9)


def test_qr_method_agrees_on_the_count(robot, base):
    qr = robot.base_parameters("qr")
    assert qr.method == "qr"
    assert qr.m == base.m
    q, qd, zeta, zetad = next(random_states(robot, 8))
    Y = robot.regressor(q, qd, zeta, zetad)
    assert_close(Y @ qr.P_m @ qr.P_p, Y, 1e-8)


# ---------------------------------------------------------------------------------------------------------------
# Independent check against Orocos KDL: RNE is linear in (m, mc, J_o), so regressor column (i, l) equals KDL's
# torque for the chain whose links all have zero parameters except W_i = e_l.


@pytest.fixture(scope="module")
def kdl():
    PyKDL = pytest.importorskip("PyKDL")
    return PyKDL, yaml.safe_load(PANDA_YAML.read_text())


def kdl_torque(PyKDL, spec, W, q, qd, qdd):
    """KDL RNE torque of the Panda kinematics (models/panda.yaml) with link parameters W (10n)."""
    chain = PyKDL.Chain()
    for i, j in enumerate(spec["joints"]):
        tree = PyKDL.Frame.DH_Craig1989(j["a"], j["alpha"], j["d"], j.get("offset", 0.0))
        chain.addSegment(PyKDL.Segment(PyKDL.Joint(PyKDL.Joint.Fixed), tree))
        Wi = W[10 * i : 10 * i + 10]
        m, h = Wi[0], Wi[1:4]
        Jo = np.array([[Wi[4], Wi[7], Wi[8]], [Wi[7], Wi[5], Wi[9]], [Wi[8], Wi[9], Wi[6]]])
        if m != 0.0:
            c = h / m
            Jc = Jo - m * (c @ c * np.eye(3) - np.outer(c, c))
        else:  # KDL builds h = m c: only h = 0 is expressible with m = 0
            assert np.all(h == 0.0)
            c, Jc = np.zeros(3), Jo
        inertia = PyKDL.RigidBodyInertia(
            float(m),
            PyKDL.Vector(*map(float, c)),
            PyKDL.RotationalInertia(Jc[0, 0], Jc[1, 1], Jc[2, 2], Jc[0, 1], Jc[0, 2], Jc[1, 2]),
        )
        # tip = frame i itself, so the inertia is given in frame i (KDL: inertia in the segment tip frame)
        chain.addSegment(PyKDL.Segment(PyKDL.Joint(PyKDL.Joint.RotZ), PyKDL.Frame.Identity(), inertia))
    solver = PyKDL.ChainIdSolver_RNE(chain, PyKDL.Vector(*spec["gravity"]))

    def jnt(x):
        a = PyKDL.JntArray(len(x))
        for k, v in enumerate(x):
            a[k] = float(v)
        return a

    tau = PyKDL.JntArray(len(q))
    wrenches = [PyKDL.Wrench()] * chain.getNrOfSegments()
    assert solver.CartToJnt(jnt(q), jnt(qd), jnt(qdd), wrenches, tau) == 0
    return np.array([tau[k] for k in range(len(q))])


def test_regressor_columns_match_kdl_unit_parameter_torques(robot, kdl):
    PyKDL, spec = kdl
    n = robot.dof
    for q, qd, _, qdd in random_states(robot, 9, n=2):
        Y = robot.regressor(q, qd, qd, qdd)
        cols = np.empty((n, 10 * n))
        for i in range(n):
            e_m = np.zeros(10 * n)
            e_m[10 * i] = 1.0
            tau_m = kdl_torque(PyKDL, spec, e_m, q, qd, qdd)
            cols[:, 10 * i] = tau_m
            for l in range(1, 10):
                # W_i = e_l has m = 0, which KDL cannot express for l in mc: use e_m + e_l, then subtract
                W = e_m.copy()
                W[10 * i + l] = 1.0
                cols[:, 10 * i + l] = kdl_torque(PyKDL, spec, W, q, qd, qdd) - tau_m
        assert_close(Y, cols, 1e-9)


# ---------------------------------------------------------------------------------------------------------------
# Errors


def test_regressor_wrong_size_raises_value_error(robot):
    z7 = np.zeros(7)
    with pytest.raises(ValueError, match=r"^zeta: expected 7 entries, got 6$"):
        robot.regressor(z7, z7, np.zeros(6), z7)
    with pytest.raises(ValueError, match=r"^q: expected 7 entries, got 8$"):
        robot.momentum_regressor(np.zeros(8), z7)
    with pytest.raises(ValueError, match=r"^qd: expected 7 entries, got 0$"):
        robot.coriolis_transpose_regressor(z7, [])
    with pytest.raises(ValueError, match=r"^q: expected a 1-D array of 7 entries, got 2 dimensions$"):
        robot.gravity_regressor(np.zeros((7, 1)))
    with pytest.raises(ValueError, match=r"^qd: expected 7 entries, got 3$"):
        robot.friction_regressor([0, 0, 0])


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_regressor_non_finite_raises_value_error(robot, bad):
    z7 = np.zeros(7)
    x = np.zeros(7)
    x[2] = bad
    with pytest.raises(ValueError, match=r"^zetad: non-finite entry at 2$"):
        robot.regressor(z7, z7, z7, x)
    with pytest.raises(ValueError, match=r"^qd: non-finite entry at 2$"):
        robot.momentum_regressor(z7, x)
    with pytest.raises(ValueError, match=r"^q: non-finite entry at 2$"):
        robot.gravity_regressor(x)
    with pytest.raises(ValueError, match=r"^qd: non-finite entry at 2$"):
        robot.friction_regressor(x)


def test_unknown_base_parameter_method_raises_value_error(robot):
    with pytest.raises(ValueError, match=r"^method: expected 'rpna' or 'qr', got 'svd'$"):
        robot.base_parameters("svd")


def test_base_parameter_project_checks_size(base):
    with pytest.raises(ValueError, match=r"^W: expected 70 entries, got 7$"):
        base.project(np.zeros(7))
