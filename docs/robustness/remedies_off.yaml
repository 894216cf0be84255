# The default before 37e77a7: no row weights near reversals, no tracking-term correction (both options off;
# the L2 filter at alpha = 10 kept). Reproduces the README's figures marked "previous default" bit for bit.
# rclrc reproduce [--noise-qd S] --config docs/robustness/remedies_off.yaml
reversal_weight_speed: 0
tracking_qd_noise: 0
joint_weights: none  # measured before the per-joint weights became the default
