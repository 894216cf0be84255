# Sidecar of iiwa14.urdf (KUKA LBR iiwa 14 R820, Drake model): what the URDF does not give. Written for
# rclrc; the URDF's header gives its source and license. Viscous friction comes from the URDF's
# <dynamics damping="0.5">. Acceleration limits and rotor data are Drake's, kept as comments in the URDF:
# armature = gear_ratio^2 * rotor_inertia = 160^2 * 1.321e-4 (joints 1-4), 100^2 * 1.321e-4 (joint 5),
# 160^2 * 4.54e-5 (joints 6, 7) [kg m^2].
urdf: iiwa14.urdf
name: iiwa14
root: base
tip: iiwa_link_ee_kuka
gravity: [0, 0, -9.81]
# Home: the arm reaches along y (q1 = 1.6) with the flange 0.55 m from the shoulder, so the Task 2 loops (x
# extent +-0.2 m, y +-0.1 m) move mostly tangentially and joint 4 stays inside its +-120 deg.
home: [1.6, 0.3, 0.1, -1.6, 0.1, 1.0, 0.2]
friction: {coulomb_smoothing: 0.01}
armature: [3.38176, 3.38176, 3.38176, 3.38176, 1.321, 1.16224, 1.16224]
limits: {qdd_max: [8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72]}
# Study gains: K_c scaled to the iiwa's torque limits (320 / 176 / 110 / 40 N m) and its rotor inertia
# (M_jj of 1.2 to 7 kg m^2, 10 to 100 times the Panda's). Task 1's excitation is weaker than the Panda's
# (lambda_min(Theta) 0.02 against 0.53, the rotor inertias dominate M), so the learning is 100 times faster:
# Gamma = 2, kappa = 10 (NOTES section 10; stable with the semi-implicit law).
controller:
  K_c: [60, 60, 40, 40, 20, 10, 10]
  Gamma: 2
  kappa: 10
