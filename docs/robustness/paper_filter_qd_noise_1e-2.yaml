# The paper's learning filter (L at α = 5) with the q̇-noise compensation for 1e-2 rad/s (remedy 2 alone).
filter_order: 1
alpha: 5
qd_noise: 0.01
# Pinned off since both remedies became the default in 37e77a7, so that this file gives the README's figures.
reversal_weight_speed: 0
tracking_qd_noise: 0
joint_weights: none  # measured before the per-joint weights became the default
