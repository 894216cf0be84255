# q̇-noise compensation (errors-in-variables bias of Θ, README Robustness) for white q̇ noise of 1e-2 rad/s,
# over the default learning filter (L² at α = 10).
qd_noise: 0.01
