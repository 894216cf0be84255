# Sidecar of gen3.urdf (Kinova Gen3 7-DoF, vision bracelet): what the URDF does not give. Written for
# rclrc; the URDF's header gives its source and license. The source gives no friction, no rotor inertia
# and no acceleration limits: qdd_max below is rclrc's choice for trajectory design, not a vendor value.
# Joints 1, 3, 5, 7 are continuous (unlimited).
urdf: gen3.urdf
name: gen3
root: base_link
tip: tool_frame
gravity: [0, 0, -9.81]
home: [0.0, 0.4, 0.0, -1.8, 0.0, -1.0, 0.0]
friction: {coulomb_smoothing: 0.01}
limits: {qdd_max: [6.0, 6.0, 6.0, 6.0, 8.0, 8.0, 8.0]}
# Study gains: K_c scaled to the Gen3's torque limits (39 / 9 N m) and kept below M_jj / T at home (joint 7:
# M_77 = 6.7e-4 kg m^2, so K_c,7 T / M_77 = 0.75 at T = 1 ms; the paper's Panda has about 1 on joint 7).
# The study is not stable on the Gen3 yet (README).
controller:
  K_c: [10, 10, 10, 10, 3, 3, 0.5]
