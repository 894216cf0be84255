# Rows near velocity reversals weighted down with v_0,j = 3 sigma-hat_j (the online q-dot noise estimate) and the
# law's tracking term corrected with the same estimate (README Robustness, "Both from the noise estimate"); p = 3,
# kappa and the rest the default. One file for every noise level, noise-free included. Since 37e77a7 both are
# the default, so this file adds nothing to it.
# rclrc reproduce [--noise-qd S] --config docs/robustness/auto_weights_tracking.yaml
reversal_weight_speed: auto
reversal_weight_noise_factor: 3
reversal_weight_power: 3
tracking_qd_noise: auto
joint_weights: none  # measured before the per-joint weights became the default
