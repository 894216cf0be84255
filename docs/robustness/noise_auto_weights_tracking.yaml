# Row weights with v_0 = 3 sigma-hat and the tracking correction with sigma-hat, every noise level, five seeds
# (README Robustness, "Both from the noise estimate").
# rclrc sweep docs/robustness/noise_auto_weights_tracking.yaml --out OUT (run from the repository root)
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--config", "docs/robustness/auto_weights_tracking.yaml"]
vary: {"--noise-qd": [0, 0.001, 0.01], "--seed": [1, 2, 3, 4, 5]}
