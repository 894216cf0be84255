# Row weights near reversals + the tracking term's correction with sigma estimated online, one config for every
# noise level, five seeds each (README Robustness, "The law's bias").
# rclrc sweep docs/robustness/noise_reversal_weights_tracking_auto.yaml --out OUT (run from the repository root)
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--config", "docs/robustness/reversal_weights_tracking_auto.yaml"]
vary: {"--noise-qd": [0, 0.001, 0.01], "--seed": [1, 2, 3, 4, 5]}
