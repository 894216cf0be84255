# The tracking term's q-dot noise correction at the noise it is configured for,
# five seeds (README Robustness, "The law's bias"). rclrc sweep docs/robustness/noise_tracking.yaml
# --out OUT (run from the repository root).
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--noise-qd", "0.01", "--config", "docs/robustness/tracking_qd_noise_1e-2.yaml"]
vary: {"--seed": [1, 2, 3, 4, 5]}
