# The paper's learning filter (L at α = 5) with the q̇-noise compensation for 1e-2 rad/s (remedy 2 alone).
filter_order: 1
alpha: 5
qd_noise: 0.01
