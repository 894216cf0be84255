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
# links are light: M_55 = 6.2e-3, M_66 = 1.3e-4 kg m^2). The study is not stable on the UR5e yet (README).
controller:
  K_c: [20, 20, 20, 2, 0.5, 0.1]
