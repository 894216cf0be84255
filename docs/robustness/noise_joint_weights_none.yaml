# q̇ measurement noise, the default before the per-joint row weights (joint_weights: none), five seeds each
# (docs/robustness.md). Table: noise_joint_weights_none_sweep.csv (measured at 37e77a7).
# rclrc sweep docs/robustness/noise_joint_weights_none.yaml --out OUT
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--config", "docs/robustness/joint_weights_none.yaml"]
vary: {"--noise-qd": [0, 0.001, 0.01], "--seed": [1, 2, 3, 4, 5]}
