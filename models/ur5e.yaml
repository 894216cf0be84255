# Sidecar of ur5e.urdf (Universal Robots UR5e): what the URDF does not give. Written for rclrc; the URDF's
# header gives its source and license. The source gives no friction (damping 0, friction 0) and no
# acceleration limits ("not publicly available"): qdd_max below is rclrc's choice for trajectory design,
# not a vendor value.
urdf: ur5e.urdf
name: ur5e
root: base_link
tip: tool0
gravity: [0, 0, -9.81]
home: [0.0, -1.3, 1.5, -1.8, -1.57, 0.0]   # elbow up, wrist away from its singularity (q5 != 0, pi)
friction: {coulomb_smoothing: 0.01}
limits: {qdd_max: [8.0, 8.0, 8.0, 12.0, 12.0, 12.0]}
# Study gains: K_c scaled to the UR5e's torque limits (150 / 28 N m) and kept below M_jj / T at home (the wrist
# links are light: M_55 = 6.2e-3, M_66 = 1.32e-4 kg m^2).
# Gamma: the paper's 0.2, except the ten estimates that act on wrist 3 alone, at 2e-4. On a joint this light an
# estimate error is a velocity feedback: Lambda M_66_hat through qdd_r = qdd_d + Lambda ed, and f_c6_hat / eps at
# zero speed through tanh(qd/eps); the 1 kHz loop needs T (K_c6 + Lambda M_66_hat + |f_c6_hat| / eps) / M_66 < 2,
# i.e. M_66_hat < 0.016 kg m^2 (120 M_66) and |f_c6_hat| < 1.6e-3 N m. With 0.2 for all, J6zz_hat reached 0.03
# in 0.25 s and the loop diverged (README). Order of the RPNA base parameters (Python:
# rclrc.Controller(rclrc.Robot.from_name("ur5e")).base_parameter_names): 29..35 are mcx6, mcy6, J6xx - J6yy,
# J6zz, J6xy, J6xz, J6yz; then f_v 36..41, f_c 42..47, f_o 48..53 (joint 6: 41, 47, 53). A --config with
# `base_parameters: qr` needs its own Gamma. Measured margins and costs: README (ur5e).
controller:
  K_c: [20, 20, 20, 2, 0.5, 0.1]
  Gamma: [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2,
          0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 2e-4, 2e-4, 2e-4, 2e-4, 2e-4, 2e-4, 2e-4,
          0.2, 0.2, 0.2, 0.2, 0.2, 2e-4, 0.2, 0.2, 0.2, 0.2, 0.2, 2e-4, 0.2, 0.2, 0.2, 0.2, 0.2, 2e-4]
