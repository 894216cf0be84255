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
# Study gains: K_c scaled to the Gen3's torque limits (39 / 9 N m) and to its light links: the period-T loop
# of K_c alone needs the eigenvalues of T M(q)^-1 K_c well below 2 over the postures Task 1 visits; with the
# axial joints 1, 3 near the folded arm's small inertia the earlier K_c = [10, 10, 10, 10, 3, 3, 0.5] reached
# 10 (the run diverged at 6 s), these reach 1.1 (3000 random postures within +-1.5 rad of home). Task 1's
# excitation is weak (lambda_min(Theta) 0.13, Panda 0.53): Gamma = 2, kappa = 10 as for the iiwa.
controller:
  K_c: [1, 10, 1, 5, 0.5, 1, 0.1]
  Gamma: 2
  kappa: 10
