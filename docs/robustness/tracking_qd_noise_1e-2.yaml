# The law's tracking term corrected for q-dot noise of 0.01 rad/s (README Robustness, "The law's bias");
# everything else the default. rclrc reproduce --noise-qd 0.01 --config docs/robustness/tracking_qd_noise_1e-2.yaml
tracking_qd_noise: 0.01
# Pinned off since both remedies became the default in 37e77a7, so that this file gives the README's figures.
reversal_weight_speed: 0
joint_weights: none  # measured before the per-joint weights became the default
