"""Tests of the rclrc Python module: dynamics identities, comparison with Orocos KDL (PyKDL), error paths.

Run by ctest (python_tests) with PYTHONPATH pointing at build/python.
"""
import math
import pathlib

import numpy as np
import pytest
import yaml

import rclrc

PANDA_YAML = pathlib.Path(__file__).resolve().parents[2] / "models" / "panda.yaml"
PANDA_URDF = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "panda.urdf"
N_STATES = 5


@pytest.fixture(scope="module")
def robot():
    return rclrc.Robot.panda()


def random_states(robot, seed):
    """Fixed-seed (q, qd, qdd) triples; q inside the position limits."""
    rng = np.random.default_rng(seed)
    lim = robot.limits
    for _ in range(N_STATES):
        q = rng.uniform(lim["q_min"], lim["q_max"])
        yield q, rng.uniform(-2.0, 2.0, robot.dof), rng.uniform(-5.0, 5.0, robot.dof)


def assert_close(a, b, tol=1e-10):
    """|a - b| <= tol (1 + |b|) entry-wise."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    err = np.max(np.abs(a - b) / (1.0 + np.abs(b)))
    assert err <= tol, f"max scaled error {err:.3e} > {tol:.1e}"


# ---------------------------------------------------------------------------------------------------------------
# Model data


def test_model_attributes(robot):
    assert robot.dof == 7
    assert robot.name == "panda"
    assert robot.home.shape == (7,)
    assert set(robot.limits) == {"q_min", "q_max", "qd_max", "qdd_max", "tau_max"}
    assert all(v.shape == (7,) for v in robot.limits.values())
    assert "panda" in repr(robot)


def test_parameters_follow_notation(robot):
    """W_i = [m, m c, J_xx, J_yy, J_zz, J_xy, J_xz, J_yz] about the frame origin, J_o = J_c + m (c^T c I - c c^T)."""
    spec = yaml.safe_load(PANDA_YAML.read_text())
    W = robot.parameters()
    assert W.shape == (70,)
    for i, j in enumerate(spec["joints"]):
        m, c = j["mass"], np.array(j["com"])
        Ixx, Iyy, Izz, Ixy, Ixz, Iyz = j["inertia"]
        Jc = np.array([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
        Jo = Jc + m * (c @ c * np.eye(3) - np.outer(c, c))
        expected = [m, *(m * c), Jo[0, 0], Jo[1, 1], Jo[2, 2], Jo[0, 1], Jo[0, 2], Jo[1, 2]]
        assert_close(W[10 * i : 10 * i + 10], expected, 1e-14)
    F = robot.friction_parameters()
    assert F.shape == (21,)
    assert_close(F[:7], [j["friction"]["viscous"] for j in spec["joints"]], 0)
    assert_close(F[7:14], [j["friction"]["coulomb"] for j in spec["joints"]], 0)
    assert_close(F[14:], [j["friction"]["offset"] for j in spec["joints"]], 0)


def test_from_yaml_matches_builtin(robot):
    other = rclrc.Robot.from_yaml(str(PANDA_YAML))
    assert_close(other.parameters(), robot.parameters(), 0)
    q = robot.home
    assert_close(other.mass_matrix(q), robot.mass_matrix(q), 0)


# ---------------------------------------------------------------------------------------------------------------
# Identities


def test_mass_matrix_symmetric_positive_definite(robot):
    for q, _, _ in random_states(robot, 1):
        M = robot.mass_matrix(q)
        assert M.shape == (7, 7)
        assert np.array_equal(M, M.T)
        assert np.linalg.eigvalsh(M).min() > 1e-4


def test_mass_matrix_columns_are_rnea_differences(robot):
    z = np.zeros(7)
    for q, _, _ in random_states(robot, 2):
        M, g = robot.mass_matrix(q), robot.gravity_torque(q)
        for j in range(7):
            e = np.eye(7)[j]
            assert_close(robot.rnea(q, z, z, e) - g, M[:, j])


def test_gravity_is_rnea_at_rest(robot):
    z = np.zeros(7)
    for q, _, _ in random_states(robot, 3):
        assert_close(robot.gravity_torque(q), robot.rnea(q, z, z, z), 1e-14)


def test_inverse_then_forward_dynamics(robot):
    for q, qd, qdd in random_states(robot, 4):
        tau = robot.inverse_dynamics(q, qd, qdd)
        assert_close(robot.forward_dynamics(q, qd, tau), qdd, 1e-9)


def test_inverse_dynamics_is_rnea_plus_friction(robot):
    F = robot.friction_parameters()
    fv, fc, fo = F[:7], F[7:14], F[14:]
    for q, qd, qdd in random_states(robot, 5):
        friction = fv * qd + fc * np.sign(qd) + fo
        assert_close(robot.friction_torque(qd), friction, 1e-15)
        assert_close(robot.inverse_dynamics(q, qd, qdd), robot.rnea(q, qd, qd, qdd) + friction, 1e-14)


def test_coriolis_matrix(robot):
    """C qd = rnea(q, qd, qd, 0) - G and dM/dt = C + C^T (central differences along qd)."""
    z = np.zeros(7)
    for q, qd, _ in random_states(robot, 6):
        C = robot.coriolis_matrix(q, qd)
        assert_close(C @ qd, robot.rnea(q, qd, qd, z) - robot.gravity_torque(q))
        h = 1e-6
        Mdot = (robot.mass_matrix(q + h * qd) - robot.mass_matrix(q - h * qd)) / (2 * h)
        assert_close(C + C.T, Mdot, 1e-7)


def test_frames_and_jacobian(robot):
    """frame_pose(0) = I, frame 7 then the 0.107 m flange offset = FK, J = finite differences of FK."""
    for q, qd, _ in random_states(robot, 7):
        T = robot.forward_kinematics(q)
        assert np.array_equal(robot.frame_pose(q, 0), np.eye(4))
        flange = np.eye(4)
        flange[2, 3] = 0.107
        assert_close(robot.frame_pose(q, 7) @ flange, T, 1e-14)
        J = robot.jacobian(q)
        assert J.shape == (6, 7)
        h = 1e-6
        Tp, Tm = robot.forward_kinematics(q + h * qd), robot.forward_kinematics(q - h * qd)
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        Rdot = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h)
        W = Rdot @ T[:3, :3].T  # skew(omega)
        omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
        assert_close(J @ qd, np.concatenate([omega, v]), 1e-7)


# ---------------------------------------------------------------------------------------------------------------
# Against Orocos KDL (independent implementation, chain built here from the DH values of models/panda.yaml)


@pytest.fixture(scope="module")
def kdl():
    PyKDL = pytest.importorskip("PyKDL")
    spec = yaml.safe_load(PANDA_YAML.read_text())
    chain = PyKDL.Chain()
    for j in spec["joints"]:
        # Modified DH: T_{i-1,i} = RotX(alpha) TransX(a) RotZ(offset) TransZ(d) RotZ(q): a fixed segment for
        # the constant part, then the joint segment whose tip is frame i (KDL inertias are in the tip frame).
        tree = PyKDL.Frame.DH_Craig1989(j["a"], j["alpha"], j["d"], j.get("offset", 0.0))
        chain.addSegment(PyKDL.Segment(PyKDL.Joint(PyKDL.Joint.Fixed), tree))
        Ixx, Iyy, Izz, Ixy, Ixz, Iyz = j["inertia"]
        inertia = PyKDL.RigidBodyInertia(
            j["mass"], PyKDL.Vector(*j["com"]), PyKDL.RotationalInertia(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)
        )
        chain.addSegment(PyKDL.Segment(PyKDL.Joint(PyKDL.Joint.RotZ), PyKDL.Frame.Identity(), inertia))
    fl = spec["flange"]
    chain.addSegment(
        PyKDL.Segment(PyKDL.Joint(PyKDL.Joint.Fixed), PyKDL.Frame.DH_Craig1989(fl["a"], fl["alpha"], fl["d"], 0.0))
    )
    gravity = PyKDL.Vector(*spec["gravity"])
    return PyKDL, chain, gravity


def jnt(PyKDL, x):
    a = PyKDL.JntArray(len(x))
    for i, v in enumerate(x):
        a[i] = float(v)
    return a


def test_rnea_matches_kdl(robot, kdl):
    PyKDL, chain, gravity = kdl
    solver = PyKDL.ChainIdSolver_RNE(chain, gravity)
    for q, qd, qdd in random_states(robot, 8):
        tau = PyKDL.JntArray(7)
        assert solver.CartToJnt(jnt(PyKDL, q), jnt(PyKDL, qd), jnt(PyKDL, qdd), [PyKDL.Wrench()] * chain.getNrOfSegments(), tau) == 0
        assert_close(robot.rnea(q, qd, qd, qdd), [tau[i] for i in range(7)])


def test_mass_matrix_matches_kdl(robot, kdl):
    PyKDL, chain, gravity = kdl
    solver = PyKDL.ChainDynParam(chain, gravity)
    for q, _, _ in random_states(robot, 9):
        M = PyKDL.JntSpaceInertiaMatrix(7)
        assert solver.JntToMass(jnt(PyKDL, q), M) == 0
        assert_close(robot.mass_matrix(q), [[M[r, c] for c in range(7)] for r in range(7)])


def test_kinematics_match_kdl(robot, kdl):
    PyKDL, chain, _ = kdl
    fk, jac_solver = PyKDL.ChainFkSolverPos_recursive(chain), PyKDL.ChainJntToJacSolver(chain)
    for q, _, _ in random_states(robot, 10):
        F = PyKDL.Frame()
        assert fk.JntToCart(jnt(PyKDL, q), F) == 0
        T = np.eye(4)
        T[:3, :3] = [[F.M[r, c] for c in range(3)] for r in range(3)]
        T[:3, 3] = [F.p[r] for r in range(3)]
        assert_close(robot.forward_kinematics(q), T)
        J = PyKDL.Jacobian(7)
        assert jac_solver.JntToJac(jnt(PyKDL, q), J) == 0
        Jk = np.array([[J[r, c] for c in range(7)] for r in range(6)])  # KDL: [linear; angular], flange point
        assert_close(robot.jacobian(q), np.vstack([Jk[3:], Jk[:3]]))


# ---------------------------------------------------------------------------------------------------------------
# Errors


def test_wrong_size_raises_value_error_naming_argument(robot):
    z7, z6 = np.zeros(7), np.zeros(6)
    with pytest.raises(ValueError, match=r"^q: expected 7 entries, got 6$"):
        robot.mass_matrix(z6)
    with pytest.raises(ValueError, match=r"^zetad: expected 7 entries, got 8$"):
        robot.rnea(z7, z7, z7, np.zeros(8))
    with pytest.raises(ValueError, match=r"^qdd: expected 7 entries, got 6$"):
        robot.inverse_dynamics(z7, z7, z6)
    with pytest.raises(ValueError, match=r"^tau: expected 7 entries, got 0$"):
        robot.forward_dynamics(z7, z7, [])
    with pytest.raises(ValueError, match=r"^qd: expected a 1-D array of 7 entries, got 2 dimensions$"):
        robot.coriolis_matrix(z7, np.zeros((7, 1)))
    with pytest.raises(ValueError, match=r"^i: expected 0\.\.7, got 8$"):
        robot.frame_pose(z7, 8)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_raises_value_error(robot, bad):
    q = np.zeros(7)
    qd = np.zeros(7)
    qd[3] = bad
    with pytest.raises(ValueError, match=r"^qd: non-finite entry at 3$"):
        robot.friction_torque(qd)
    with pytest.raises(ValueError, match=r"^zeta: non-finite entry at 3$"):
        robot.rnea(q, q, qd, q)
    q[0] = bad
    with pytest.raises(ValueError, match=r"^q: non-finite entry at 0$"):
        robot.jacobian(q)


def test_rejected_input_leaves_results_unchanged(robot):
    q, qd, qdd = next(random_states(robot, 11))
    before = robot.inverse_dynamics(q, qd, qdd)
    with pytest.raises(ValueError):
        robot.inverse_dynamics(q, qd, np.full(7, np.nan))
    assert np.array_equal(robot.inverse_dynamics(q, qd, qdd), before)


def test_lists_are_accepted(robot):
    q = robot.home
    assert_close(robot.gravity_torque(list(q)), robot.gravity_torque(q), 0)


def test_load_error_on_bad_yaml(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\njoints:\n  - {a: 0, alpha: 0, d: 0, type: revolute, mass: oops}\n")
    with pytest.raises(rclrc.LoadError, match="bad.yaml") as info:
        rclrc.Robot.from_yaml(str(bad))
    assert "joints[0].mass" in str(info.value)
    assert issubclass(rclrc.LoadError, RuntimeError)


def test_load_error_on_missing_file(tmp_path):
    with pytest.raises(rclrc.LoadError, match="nope.yaml"):
        rclrc.Robot.from_yaml(str(tmp_path / "nope.yaml"))


def test_from_urdf_missing_file(tmp_path):
    with pytest.raises(rclrc.LoadError, match="nope.urdf"):
        rclrc.Robot.from_urdf(str(tmp_path / "nope.urdf"), "base", "tip")


def test_from_urdf_panda_matches_builtin(robot, tmp_path):
    """tests/data/panda.urdf (panda_link0 -> panda_link8) is the built-in Panda plus the franka_ros hand, fixed
    to link 8 and so merged into link 7, and gravity 9.81 (the Model default; URDF has none) instead of the
    9.80665 of models/panda.yaml. Without the hand's inertial it has the dynamics of Robot.panda()."""
    text = PANDA_URDF.read_text()
    b = text.index('<link name="panda_hand">')
    e = text.index("</link>", b) + len("</link>")
    no_hand = tmp_path / "panda_no_hand.urdf"
    no_hand.write_text(text[:b] + '<link name="panda_hand"/>' + text[e:])
    urdf = rclrc.Robot.from_urdf(str(no_hand), "panda_link0", "panda_link8")
    assert urdf.dof == 7
    assert_close(urdf.parameters(), robot.parameters(), 1e-15)
    assert_close(urdf.friction_parameters()[:14], robot.friction_parameters()[:14], 0)
    g_ratio = 9.81 / 9.80665
    for q, qd, qdd in random_states(robot, 12):
        assert_close(urdf.mass_matrix(q), robot.mass_matrix(q), 1e-12)
        assert_close(urdf.coriolis_matrix(q, qd), robot.coriolis_matrix(q, qd), 1e-12)
        assert_close(urdf.gravity_torque(q), g_ratio * robot.gravity_torque(q), 1e-12)
        assert_close(
            urdf.rnea(q, qd, qd, qdd) - urdf.gravity_torque(q), robot.rnea(q, qd, qd, qdd) - robot.gravity_torque(q)
        )
        assert_close(urdf.forward_kinematics(q), robot.forward_kinematics(q), 1e-12)
    # With the hand (0.73 kg) merged into link 7, links 1..6 are unchanged.
    full = rclrc.Robot.from_urdf(str(PANDA_URDF), "panda_link0", "panda_link8")
    assert_close(full.parameters()[:60], robot.parameters()[:60], 1e-15)
    assert abs(full.parameters()[60] - (robot.parameters()[60] + 0.73)) < 1e-12


def test_to_mjcf(robot):
    """One nested body with one hinge and one inertial per link, the masses of the model, parseable XML."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(robot.to_mjcf())
    assert root.tag == "mujoco"
    bodies = root.findall(".//body")
    assert len(bodies) == robot.dof
    assert all(b.find("joint").get("type") == "hinge" for b in bodies)
    W = robot.parameters()
    masses = [float(b.find("inertial").get("mass")) for b in bodies]
    assert_close(masses, W[0::10], 1e-15)


# ---------------------------------------------------------------------------------------------------------------
# Built-in arms by name


@pytest.mark.parametrize("name,dof,m", [("panda", 7, 43), ("ur5e", 6, 36), ("iiwa14", 7, 48), ("gen3", 7, 43)])
def test_from_name_builtin_arms(name, dof, m):
    r = rclrc.Robot.from_name(name)
    assert r.name == name and r.dof == dof
    assert len(r.base_parameters().names) == m
    # The file forms give the same model: the sidecar, and the URDF with its sidecar beside it.
    if name != "panda":
        models = pathlib.Path(__file__).resolve().parents[2] / "models"
        for path in (models / (name + ".yaml"), models / (name + ".urdf")):
            f = rclrc.Robot.from_name(str(path))
            assert np.array_equal(f.parameters(), r.parameters()) and np.array_equal(f.home, r.home)
    # Regressor identity with the armature column block (iiwa) or without it.
    q, qd, qdd = r.home, np.linspace(-0.5, 0.5, dof), np.linspace(1.0, -1.0, dof)
    W = r.inertial_parameters()
    assert W.size == (11 if r.armature.any() else 10) * dof
    assert_close(r.regressor(q, qd, qd, qdd) @ W, r.rnea(q, qd, qd, qdd), 1e-12)
    with pytest.raises(rclrc.LoadError, match="not a built-in robot"):
        rclrc.Robot.from_name("ur10")
