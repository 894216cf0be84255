# A 60 s excitation window (for Task 1 run twice: `--payload 1e-9,0,0,0 --payload-time 30`, a payload of 1e-9 kg
# that only repeats Task 1 from 30 s; README Robustness, "The default", the 1e-3 row). Everything else the default.
tau_d: 60
joint_weights: none  # measured before the per-joint weights became the default
