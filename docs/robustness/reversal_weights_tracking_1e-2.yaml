# Rows near velocity reversals weighted down (v_0 = 0.03 rad/s, p = 3) and the law's tracking term corrected for
# q-dot noise of 0.01 rad/s (README Robustness, "The law's bias"); kappa and the rest the default.
# rclrc reproduce --noise-qd 0.01 --config docs/robustness/reversal_weights_tracking_1e-2.yaml
reversal_weight_speed: 0.03
reversal_weight_power: 3
tracking_qd_noise: 0.01
joint_weights: none  # measured before the per-joint weights became the default
