# The compensation configured for 1e-2 rad/s on noise-free measurements (σ overestimated), five seeds (README).
# rclrc sweep docs/robustness/noise_compensated_misconfigured.yaml --out OUT   (run from the repository root)
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--noise-qd", "0", "--config", "docs/robustness/qd_noise_1e-2.yaml"]
vary: {"--seed": [1, 2, 3, 4, 5]}
