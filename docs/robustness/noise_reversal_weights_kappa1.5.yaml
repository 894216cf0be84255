# q̇ measurement noise with rows near velocity reversals weighted down and kappa = 1.5 (README Robustness,
# "Row weights near reversals"), five seeds each. rclrc sweep docs/robustness/noise_reversal_weights_kappa1.5.yaml --out OUT
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--config", "docs/robustness/reversal_weights_kappa1.5.yaml"]
vary: {"--noise-qd": [0, 0.001, 0.01], "--seed": [1, 2, 3, 4, 5]}
