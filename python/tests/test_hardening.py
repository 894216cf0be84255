"""Issue 13 (hardening) from Python: each test reproduces a defect that was fixed."""
import numpy as np
import pytest

import rclrc

TWO_JOINTS = """joints:
  - {a: 0, alpha: 0, d: 0.3, mass: 2, com: [0, 0, 0.1], inertia: [0.1, 0.1, 0.1, 0, 0, 0]}
  - {a: 0.5, alpha: 1.5707963, d: 0, mass: 1, com: [0.1, 0, 0], inertia: [0.1, 0.1, 0.1, 0, 0, 0]}
"""


@pytest.fixture(scope="module")
def robot():
    return rclrc.Robot.panda()


def test_true_parameters_of_another_joint_count(robot, tmp_path):
    # Item 1: a 9-joint model wrote past a heap buffer.
    path = tmp_path / "two.yaml"
    path.write_text(TWO_JOINTS)
    other = rclrc.Robot.from_yaml(str(path))
    ctrl = rclrc.Controller(robot)
    with pytest.raises(ValueError, match="expected 7 joints, got 2"):
        ctrl.true_parameters(other)
    assert ctrl.true_parameters(robot).shape == (ctrl.N,)


@pytest.mark.parametrize("value", [1e20, float("nan"), float("inf"), -float("inf"), 2.5])
def test_integer_gains_checked_before_the_cast(robot, value):
    # Item 5: 1e20, NaN and Inf were cast to long long before the range check (undefined behaviour).
    with pytest.raises(ValueError, match="check_every: expected an integer >= 1"):
        rclrc.Controller(robot, check_every=value)


def test_explicit_update_must_be_a_bool(robot):
    # Item 14: "yes" raised pybind11's bare "Unable to cast".
    with pytest.raises(ValueError, match="explicit_update: expected True or False, got 'yes'"):
        rclrc.Controller(robot, explicit_update="yes")
    assert rclrc.Controller(robot, explicit_update=True).N > 0


def test_window_too_large_is_a_clear_error(robot):
    # Item 14: tau_d = 1e5 allocated the excitation memory first and raised a bare MemoryError.
    with pytest.raises(ValueError, match="tau_d: the excitation window"):
        rclrc.Controller(robot, tau_d=1e5)


def test_load_error_with_non_utf8_bytes(robot, tmp_path):
    # Item 14: the message quoting the file's bytes was empty.
    path = tmp_path / "bad.yaml"
    path.write_bytes(b"k\xff\xfe: 1\n")
    with pytest.raises(rclrc.LoadError) as info:
        rclrc.Controller.from_yaml(robot, str(path))
    msg = str(info.value)
    assert str(path) in msg and "unknown key" in msg and "\\xff" in msg, msg
