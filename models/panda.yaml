# Franka Emika Panda (FER), modified DH (Craig). Written from the facts in the project data file
# (panda_gaz2019.yaml): kinematics and limits from Franka's documentation ("control parameters"), link inertial
# parameters = Gaz et al., RA-L 4(4) 2019, feasible set p_hat (supplementary Tables VIII and IX; c1z = 0, the
# published value of c6z kept), linear friction from Table III, column pi_hat_CLS. Gravity g0 = 9.80665 of the
# same source. No hand, no rotor inertia. Coulomb friction uses exact sign (no coulomb_smoothing).
name: panda
gravity: [0, 0, -9.80665]
joints:
  - {a: 0.0, alpha: 0.0, d: 0.333, offset: 0.0, type: revolute,
     mass: 4.970684, com: [3.875e-03, 2.081e-03, 0.0],
     inertia: [7.0337e-01, 7.0661e-01, 9.1170e-03, -1.3900e-04, 6.7720e-03, 1.9169e-02],
     friction: {viscous: 0.0665, coulomb: 0.2450, offset: -0.1073},
     limits: {q_min: -2.8973, q_max: 2.8973, qd_max: 2.1750, qdd_max: 15.0, tau_max: 87}}
  - {a: 0.0, alpha: -1.5707963267948966, d: 0.0, offset: 0.0, type: revolute,
     mass: 0.646926, com: [-3.141e-03, -2.872e-02, 3.495e-03],
     inertia: [7.9620e-03, 2.8110e-02, 2.5995e-02, -3.9250e-03, 1.0254e-02, 7.0400e-04],
     friction: {viscous: 0.1987, coulomb: 0.1523, offset: -0.1566},
     limits: {q_min: -1.7628, q_max: 1.7628, qd_max: 2.1750, qdd_max: 7.5, tau_max: 87}}
  - {a: 0.0, alpha: 1.5707963267948966, d: 0.316, offset: 0.0, type: revolute,
     mass: 3.228604, com: [2.7518e-02, 3.9252e-02, -6.6502e-02],
     inertia: [3.7242e-02, 3.6155e-02, 1.0830e-02, -4.7610e-03, -1.1396e-02, -1.2805e-02],
     friction: {viscous: 0.0399, coulomb: 0.1827, offset: -0.0686},
     limits: {q_min: -2.8973, q_max: 2.8973, qd_max: 2.1750, qdd_max: 10.0, tau_max: 87}}
  - {a: 0.0825, alpha: 1.5707963267948966, d: 0.0, offset: 0.0, type: revolute,
     mass: 3.587895, com: [-5.317e-02, 1.04419e-01, 2.7454e-02],
     inertia: [2.5853e-02, 1.9552e-02, 2.8323e-02, 7.7960e-03, -1.3320e-03, 8.6410e-03],
     friction: {viscous: 0.2257, coulomb: 0.3591, offset: -0.2522},
     limits: {q_min: -3.0718, q_max: -0.0698, qd_max: 2.1750, qdd_max: 12.5, tau_max: 87}}
  - {a: -0.0825, alpha: -1.5707963267948966, d: 0.384, offset: 0.0, type: revolute,
     mass: 1.225946, com: [-1.1953e-02, 4.1065e-02, -3.8437e-02],
     inertia: [3.5549e-02, 2.9474e-02, 8.6270e-03, -2.1170e-03, -4.0370e-03, 2.2900e-04],
     friction: {viscous: 0.1023, coulomb: 0.2669, offset: 0.0045},
     limits: {q_min: -2.8973, q_max: 2.8973, qd_max: 2.6100, qdd_max: 15.0, tau_max: 12}}
  - {a: 0.0, alpha: 1.5707963267948966, d: 0.0, offset: 0.0, type: revolute,
     mass: 1.666555, com: [6.0149e-02, -1.4117e-02, -1.0517e-02],
     inertia: [1.9640e-03, 4.3540e-03, 5.4330e-03, 1.0900e-04, -1.1580e-03, 3.4100e-04],
     friction: {viscous: -0.0132, coulomb: 0.1658, offset: 0.0910},
     limits: {q_min: -0.0175, q_max: 3.7525, qd_max: 2.6100, qdd_max: 20.0, tau_max: 12}}
  - {a: 0.088, alpha: 1.5707963267948966, d: 0.0, offset: 0.0, type: revolute,
     mass: 7.35522e-01, com: [1.0517e-02, -4.252e-03, 6.1597e-02],
     inertia: [1.2516e-02, 1.0027e-02, 4.8150e-03, -4.2800e-04, -1.1960e-03, -7.4100e-04],
     friction: {viscous: 0.0638, coulomb: 0.2109, offset: -0.0127},
     limits: {q_min: -2.8973, q_max: 2.8973, qd_max: 2.6100, qdd_max: 20.0, tau_max: 12}}
flange: {a: 0.0, alpha: 0.0, d: 0.107}
home: [0.0, -0.6, 0.0, -2.25, 0.0, 1.5, 0.8]
