# Rows near velocity reversals weighted down (v_0 = 0.03 rad/s, p = 3) and the law's tracking term corrected for
# q-dot noise estimated online (README Robustness, "The law's bias"); kappa and the rest the default.
# rclrc reproduce [--noise-qd S] --config docs/robustness/reversal_weights_tracking_auto.yaml
reversal_weight_speed: 0.03
reversal_weight_power: 3
tracking_qd_noise: auto
joint_weights: none  # measured before the per-joint weights became the default
