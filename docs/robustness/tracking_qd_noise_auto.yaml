# The law's tracking term corrected for q-dot noise estimated online (README Robustness, "The law's bias");
# everything else the default. rclrc reproduce [--noise-qd S] --config docs/robustness/tracking_qd_noise_auto.yaml
tracking_qd_noise: auto
# Pinned off since both remedies became the default in 37e77a7, so that this file gives the README's figures.
reversal_weight_speed: 0
joint_weights: none  # measured before the per-joint weights became the default
