# q̇-noise compensation (errors-in-variables bias of Θ, README Robustness) for white q̇ noise of 1e-2 rad/s,
# over the default learning filter (L² at α = 10).
qd_noise: 0.01
# Pinned off since both remedies became the default in 37e77a7, so that this file gives the README's figures.
reversal_weight_speed: 0
tracking_qd_noise: 0
joint_weights: none  # measured before the per-joint weights became the default
