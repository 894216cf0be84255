# q̇ measurement noise with the previous default (both remedies off: docs/robustness/remedies_off.yaml), five
# seeds each (README, Robustness: the "previous default" rows). Table: noise_remedies_off_sweep.csv.
# rclrc sweep docs/robustness/noise_remedies_off.yaml --out OUT
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--config", "docs/robustness/remedies_off.yaml"]
vary: {"--noise-qd": [0, 0.001, 0.01], "--seed": [1, 2, 3, 4, 5]}
