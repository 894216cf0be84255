# q̇-noise compensation at 1e-3 rad/s, default filter, five seeds (README, Robustness).
# rclrc sweep docs/robustness/noise_compensated_1e-3.yaml --out OUT   (run from the repository root)
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--noise-qd", "0.001", "--config", "docs/robustness/qd_noise_1e-3.yaml"]
vary: {"--seed": [1, 2, 3, 4, 5]}
