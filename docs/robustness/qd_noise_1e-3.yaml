# q̇-noise compensation for white q̇ noise of 1e-3 rad/s, over the default learning filter (L² at α = 10).
qd_noise: 0.001
