# q̇-noise compensation at the noise it is configured for, default filter, five seeds (README, Robustness).
# rclrc sweep docs/robustness/noise_compensated.yaml --out OUT   (run from the repository root)
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--noise-qd", "0.01", "--config", "docs/robustness/qd_noise_1e-2.yaml"]
vary: {"--seed": [1, 2, 3, 4, 5]}
