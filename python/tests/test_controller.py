"""Tests of rclrc.Controller: shapes, bad input leaves the state unchanged, gains and YAML errors."""
import numpy as np
import pytest

import rclrc


@pytest.fixture(scope="module")
def robot():
    return rclrc.Robot.panda()


def ref(robot, t):
    j = np.arange(robot.dof)
    w = 0.9 + 0.31 * j
    q_d = 0.5 * np.sin(w * t + 0.4 * j)
    return q_d, 0.5 * w * np.cos(w * t + 0.4 * j), -0.5 * w * w * np.sin(w * t + 0.4 * j)


def run(ctrl, robot, steps, t0=0.0):
    tau = None
    for k in range(steps):
        q_d, qd_d, qdd_d = ref(robot, t0 + 1e-3 * k)
        tau = ctrl.step(q_d - 0.01, qd_d - 0.01, q_d, qd_d, qdd_d)
    return tau


def test_step_shapes_and_properties(robot):
    ctrl = rclrc.Controller(robot, "rclrc", dt=1e-3, tau_d=2.0)
    n, N = robot.dof, ctrl.N
    tau = run(ctrl, robot, 300)
    assert tau.shape == (n,) and np.all(np.isfinite(tau))
    assert ctrl.m + 3 * n == N
    assert ctrl.estimate.shape == (N,)
    assert ctrl.filtered_regressor.shape == (n, N)
    assert ctrl.filtered_torque.shape == (n,)
    assert ctrl.excitation_matrix.shape == (N, N)
    assert ctrl.least_squares_estimate.shape == (N,)
    assert ctrl.excitation_min_eig >= 0.0
    assert len(ctrl.base_parameter_names) == ctrl.m
    W = ctrl.true_parameters(robot)
    assert W.shape == (N,) and np.linalg.norm(W) > 0


@pytest.mark.parametrize("kind", ["rclrc", "clrc", "slotine_li", "carc"])
def test_bad_input_leaves_state_unchanged(robot, kind):
    a = rclrc.Controller(robot, kind)
    b = rclrc.Controller(robot, kind)
    run(a, robot, 200)
    run(b, robot, 200)
    W, Pf, tf = a.estimate, a.filtered_regressor, a.filtered_torque
    q_d, qd_d, qdd_d = ref(robot, 0.2)
    bad_nan = q_d.copy()
    bad_nan[2] = np.nan
    for args in ([bad_nan, qd_d, q_d, qd_d, qdd_d], [q_d, qd_d, q_d, qd_d[:-1], qdd_d],
                 [q_d, qd_d, q_d, qd_d, np.full(robot.dof, np.inf)]):
        with pytest.raises(ValueError):
            a.step(*args)
        assert np.array_equal(a.estimate, W)
        assert np.array_equal(a.filtered_regressor, Pf)
        assert np.array_equal(a.filtered_torque, tf)
    # The next valid steps are those of a controller that never saw the bad input.
    assert np.array_equal(run(a, robot, 20, 0.2), run(b, robot, 20, 0.2))
    assert np.array_equal(a.estimate, b.estimate)


def test_safeguards(robot):
    """Issue #13: an implausible speed is refused with the state unchanged; the estimate stays in its ball."""
    a = rclrc.Controller(robot, "carc")
    b = rclrc.Controller(robot, "carc")
    run(a, robot, 200)
    run(b, robot, 200)
    assert a.projection_radius > 0 and a.projection_center.shape == (a.N,)
    W = a.estimate
    q_d, qd_d, qdd_d = ref(robot, 0.2)
    qd = qd_d.copy()
    qd[1] = 1e6
    with pytest.raises(ValueError, match="qd_bound"):
        a.step(q_d, qd, q_d, qd_d, qdd_d)
    assert np.array_equal(a.estimate, W)
    assert np.array_equal(run(a, robot, 20, 0.2), run(b, robot, 20, 0.2))
    # A constant 0.5 rad measurement error (no plant gives it): the estimate is held in the ball.
    for k in range(3000):
        q_d, qd_d, qdd_d = ref(robot, 1e-3 * k)
        a.step(q_d - 0.5, qd_d, q_d, qd_d, qdd_d)
        assert a.projection_distance <= a.projection_radius * (1 + 1e-9)
    off = rclrc.Controller(robot, "carc", projection_scale=0.0)
    assert off.projection_radius == 0.0
    rclrc.Controller(robot, qd_bound=3.0)
    rclrc.Controller(robot, qd_noise=[0.01] * robot.dof)  # the q-dot noise compensation (docs/robustness.md)
    rclrc.Controller(robot, tracking_qd_noise=0.0)  # off; this Panda's exact-sign Coulomb term refuses > 0
    with pytest.raises(ValueError, match="exact-sign"):
        rclrc.Controller(robot, tracking_qd_noise=0.003)
    ta = rclrc.Controller(robot, tracking_qd_noise="auto", tau_d=2.0)  # auto: the viscous entries only here
    assert np.all(np.isfinite(run(ta, robot, 300)))
    w = rclrc.Controller(robot, reversal_weight_speed=0.03, reversal_weight_power=2.0, tau_d=2.0)  # row weights
    assert np.all(np.isfinite(run(w, robot, 300)))
    # v_0 from the online q-dot noise estimate (allowed with an exact-sign Coulomb term: no tracking correction)
    wa = rclrc.Controller(robot, reversal_weight_speed="auto", reversal_weight_noise_factor=2.0, tau_d=2.0)
    assert np.all(np.isfinite(run(wa, robot, 300)))
    # Both autos are the default (the same as asking for them); auto weights yield to a given qd_noise.
    d, e = rclrc.Controller(robot, tau_d=2.0), rclrc.Controller(robot, reversal_weight_speed="auto",
                                                                 tracking_qd_noise="auto", tau_d=2.0)
    assert np.array_equal(run(d, robot, 300), run(e, robot, 300))
    o = rclrc.Controller(robot, reversal_weight_speed=0.0, tracking_qd_noise=0.0, tau_d=2.0)  # both off
    assert not np.array_equal(run(o, robot, 300), run(rclrc.Controller(robot, tau_d=2.0), robot, 300))
    rclrc.Controller(robot, reversal_weight_speed="auto", qd_noise=0.01)
    for kwargs in ({"projection_scale": -1.0}, {"reversal_weight_speed": "auto", "reversal_weight_noise_factor": 0.0},
                   {"qd_bound": -1.0}, {"Lambda": 1e9}, {"kappa": 1e300},
                   {"Gamma": 1e300}, {"qd_noise": -0.01}, {"qd_noise": [0.01, 0.01]},
                   {"reversal_weight_speed": -0.1}, {"reversal_weight_power": 0.0},
                   {"reversal_weight_speed": 0.03, "qd_noise": 0.01}, {"tracking_qd_noise": -0.01},
                   {"tracking_qd_noise": [0.01, 0.01]}):
        with pytest.raises(ValueError):
            rclrc.Controller(robot, **kwargs)


def test_joint_weights(robot):
    # 'auto' by default, from the mass matrix's rows at home (the heaviest joint's weight 1); 'none' off;
    # given weights as they are; errors raise ValueError naming the field.
    row = np.linalg.norm(np.asarray(robot.mass_matrix(robot.home)), axis=1)
    a = rclrc.Controller(robot, joint_weights="auto", tau_d=2.0)
    assert np.allclose(a.joint_weights, (row.max() / row) ** 2, rtol=1e-12)
    assert np.array_equal(rclrc.Controller(robot).joint_weights, a.joint_weights)
    assert rclrc.Controller(robot, joint_weights="none").joint_weights.size == 0
    g = rclrc.Controller(robot, joint_weights=[1, 2, 3, 4, 5, 6, 7])
    assert np.allclose(g.joint_weights, np.arange(1, 8), rtol=1e-15)
    tau_a = run(a, robot, 300)
    assert np.all(np.isfinite(tau_a))
    unweighted = rclrc.Controller(robot, joint_weights="none", tau_d=2.0)
    assert not np.array_equal(tau_a, run(unweighted, robot, 300))
    for kwargs in ({"joint_weights": "heavy"}, {"joint_weights": [1.0, 2.0]}, {"joint_weights": 0.0},
                   {"joint_weights": [1.0] * 7, "qd_noise": 0.01}):
        with pytest.raises(ValueError, match="joint_weights"):
            rclrc.Controller(robot, **kwargs)


def test_gains(robot):
    N = rclrc.Controller(robot).N
    c = rclrc.Controller(robot, "clrc", Gamma=np.full(N, 0.3), Lambda=[5] * robot.dof, K_c=10.0, alpha=4.0,
                         lambda_d=40.0, kappa=2.0, sigma=0.0, accept_min_speed=0.1, check_every=5, block_steps=50)
    assert c.kind == "clrc"
    rclrc.Controller(robot, Gamma=0.5 * np.eye(N))
    assert rclrc.Controller(robot, base_parameters="qr").N == N  # same count by either method
    # Spreading a check changes only when a new Theta_e is used: one-period and 4-period spreads select alike.
    one = rclrc.Controller(robot, spread_steps=1, iterations_per_step=0, selection_margin=0.0)
    four = rclrc.Controller(robot, spread_steps=4, iterations_per_step=2)
    seen = {"one": [], "four": []}
    for k in range(3000):
        q_d, qd_d, qdd_d = ref(robot, 0.2 + 1e-3 * k)
        for name, c in (("one", one), ("four", four)):
            c.step(q_d - 0.01, qd_d - 0.01, q_d, qd_d, qdd_d)
            if not seen[name] or seen[name][-1] != c.excitation_min_eig:
                seen[name].append(c.excitation_min_eig)
    # Same measured data, so the same sequence of sigma_e; the spread one is at most one behind. Compared above
    # the rounding floor: while Theta is singular to rounding (sigma_e ~ 1e-27), a check's inverse iterations can
    # outlast check_every periods, so the spread one skips a check there (the native build does), and its later
    # iterations start from another vector: the same sigma_e to the iterations' tolerance, not bit for bit (the
    # C++ test SpreadCheckSelectsTheSameAsOnePush keeps the bitwise claim on data without such a floor).
    one_s = [s for s in seen["one"] if s > 1e-12]
    four_s = [s for s in seen["four"] if s > 1e-12]
    assert len(one_s) > 20
    assert len(one_s) - 1 <= len(four_s) <= len(one_s)
    np.testing.assert_allclose(four_s, one_s[: len(four_s)], rtol=1e-9, atol=0)
    for kwargs in ({"alpha": 0.0}, {"K_c": [1, 2]}, {"Gamma": -np.eye(N)}, {"gamma": 1.0}, {"check_every": 0},
                   {"spread_steps": 0}, {"iterations_per_step": -1}, {"selection_margin": -0.1},
                   {"base_parameters": "svd"}):
        with pytest.raises(ValueError):
            rclrc.Controller(robot, **kwargs)
    with pytest.raises(ValueError):
        rclrc.Controller(robot, "nonsense")


def test_from_yaml(robot, tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("controller: carc\nGamma: 0.1\nK_c: 15\n")
    c = rclrc.Controller.from_yaml(robot, str(good))
    assert c.kind == "carc"
    assert run(c, robot, 5).shape == (robot.dof,)
    for text, field in (("alpha: -1\n", "alpha"), ("K_c: [1, 2, 3]\n", "K_c"), ("foo: 1\n", "foo"),
                        ("update: sideways\n", "update")):
        bad = tmp_path / "bad.yaml"
        bad.write_text(text)
        with pytest.raises(rclrc.LoadError, match=field):
            rclrc.Controller.from_yaml(robot, str(bad))
    with pytest.raises(rclrc.LoadError):
        rclrc.Controller.from_yaml(robot, str(tmp_path / "missing.yaml"))
