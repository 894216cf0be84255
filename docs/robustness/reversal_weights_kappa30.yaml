# Controller config for the arms whose sidecar sets kappa = 10 (iiwa14, gen3): the row weights near velocity
# reversals with kappa three times the arm's own, as reversal_weights_kappa3.yaml is for the Panda's kappa = 1
# (README Robustness, "Row weights near reversals").
# rclrc reproduce --robot iiwa14 --config docs/robustness/reversal_weights_kappa30.yaml
reversal_weight_speed: 0.03
reversal_weight_power: 3
kappa: 30
# Pinned off since both remedies became the default in 37e77a7, so that this file gives the README's figures.
tracking_qd_noise: 0
joint_weights: none  # measured before the per-joint weights became the default
