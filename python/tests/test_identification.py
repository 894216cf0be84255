"""rclrc.load_log and rclrc.identify on a synthetic log of the model's own dynamics, and bad logs. (The real Panda
log is scored by tests/identify_real_test.py, a ctest entry of its own that is reported as skipped without it.)"""

import numpy as np
import pytest

import rclrc


def synthetic_log(robot, path, seconds=12.0, dt=1e-3):
    """Multi-sine joint motion and its exact inverse-dynamics torque, written as a CSV log."""
    n = robot.dof
    t = np.arange(0.0, seconds, dt)
    j = np.arange(n)
    w1, w2 = 0.7 + 0.23 * j, 1.9 + 0.11 * j
    q = robot.home + 0.6 * np.sin(np.outer(t, w1) + 0.3 * j) + 0.2 * np.cos(np.outer(t, w2))
    qd = 0.6 * w1 * np.cos(np.outer(t, w1) + 0.3 * j) - 0.2 * w2 * np.sin(np.outer(t, w2))
    qdd = -0.6 * w1 ** 2 * np.sin(np.outer(t, w1) + 0.3 * j) - 0.2 * w2 ** 2 * np.cos(np.outer(t, w2))
    tau = np.array([robot.inverse_dynamics(q[k], qd[k], qdd[k]) for k in range(len(t))])
    header = ["t"] + [f"{p}{i}" for p in ("q", "qd", "tau") for i in range(1, n + 1)]
    np.savetxt(path, np.column_stack([t, q, qd, tau]), delimiter=",", header=",".join(header), comments="", fmt="%.12g")
    return t, q, qd, tau


def test_load_log_and_identify_a_synthetic_log(tmp_path):
    robot = rclrc.Robot.panda()
    path = str(tmp_path / "log.csv")
    t, q, qd, tau = synthetic_log(robot, path)
    log = rclrc.load_log(path)
    assert log.samples == len(t) and log.dof == 7
    np.testing.assert_allclose(log.q, q, rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(log.tau, tau, rtol=1e-11, atol=1e-10)
    bp = robot.base_parameters()
    truth = np.concatenate([bp.P_p @ robot.parameters(), robot.friction_parameters()])
    r = rclrc.identify(robot, log, method="af", alpha=50, coulomb_smoothing=0.01)
    assert len(r["estimate"]) == len(truth) == len(r["names"]) == 64
    assert r["names"][bp.m] == "fv1" and r["names"][-1] == "fo7"
    # The same model generated the torque: the prior is the truth, and af gets close to it.
    assert r["prior_validation_rel_rms"] < 1e-2
    assert r["validation_rel_rms"] < 1e-2
    assert np.linalg.norm(r["estimate"][:bp.m] - truth[:bp.m]) / np.linalg.norm(truth[:bp.m]) < 1e-2
    # The q-dot noise of a noise-free log is ~0; compensating for it ('auto') changes the estimate little.
    assert np.all(rclrc.estimate_qd_noise(log) < 1e-5)
    r3 = rclrc.identify(robot, log, method="af", alpha=50, coulomb_smoothing=0.01, qd_noise="auto")
    assert abs(r3["validation_rel_rms"] - r["validation_rel_rms"]) < 1e-3
    with pytest.raises(ValueError, match="qd_noise"):
        rclrc.identify(robot, log, qd_noise="often")
    with pytest.raises(ValueError, match="qd_noise"):
        rclrc.identify(robot, log, qd_noise=-1.0)
    # A path works as well as a Log, and the ranges are reported in seconds.
    r2 = rclrc.identify(robot, path, method="idim", train=(0.0, 0.6), validate=(0.6, 1.0))
    assert r2["train_s"][0] == pytest.approx(2.0) and r2["validate_s"][0] == pytest.approx(2.0 + 0.6 * (t[-1] - 2.0))


def test_errors_are_value_errors(tmp_path):
    robot = rclrc.Robot.panda()
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q1,qd1,tau1\n0,1,1,1\n0.001,1,x,1\n")
    with pytest.raises(ValueError, match=r"bad.csv: line 3: column 3 \(qd1\): not a number 'x'"):
        rclrc.load_log(str(bad))
    with pytest.raises(ValueError, match="no such file"):
        rclrc.load_log(str(tmp_path / "missing.csv"))
    bad.write_text("t,q1,qd1,tau1\n0,1,1,1\n0.001,1,1,1\n")
    with pytest.raises(ValueError, match="the log has 1 joints"):
        rclrc.identify(robot, str(bad))
    path = str(tmp_path / "log.csv")
    synthetic_log(robot, path, seconds=4.0)
    with pytest.raises(ValueError, match="unknown identification method"):
        rclrc.identify(robot, path, method="ls")
    with pytest.raises(ValueError, match="train"):
        rclrc.identify(robot, path, train=(0.8, 0.2))
    with pytest.raises(ValueError, match="train"):
        rclrc.identify(robot, path, train="0:1")
