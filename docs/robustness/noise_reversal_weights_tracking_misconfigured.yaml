# Row weights near reversals + the tracking term's q-dot noise correction for 0.01 rad/s on noise-free data (sigma
# overestimated), five seeds (README Robustness, "The law's bias"). rclrc sweep docs/robustness/noise_reversal_weights_tracking_misconfigured.yaml
# --out OUT (run from the repository root).
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--noise-qd", "0", "--config", "docs/robustness/reversal_weights_tracking_1e-2.yaml"]
vary: {"--seed": [1, 2, 3, 4, 5]}
