# Controller config: rows near velocity reversals weighted down and kappa = 3 (README Robustness, "Row weights
# near reversals"); everything else the default. rclrc reproduce --config docs/robustness/reversal_weights_kappa3.yaml
reversal_weight_speed: 0.03
reversal_weight_power: 3
kappa: 3
# Pinned off since both remedies became the default in 37e77a7, so that this file gives the README's figures.
tracking_qd_noise: 0
joint_weights: none  # measured before the per-joint weights became the default
