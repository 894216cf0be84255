# Bias and spread of the estimate at q-dot noise 1e-3 with the current default (the per-joint weights on): Task 1
# of seed 3, ten independent noise streams, the estimate at 100 s (docs/robustness.md, "Per-joint weights").
# rclrc sweep docs/robustness/noise_streams_seed3_1e-3_joint_weights.yaml --out OUT
# scripts/estimate_bias.py OUT --reference REF   (REF: rclrc reproduce --seed 3 --duration 101
#                                                 --controllers rclrc --no-plots --out REF, noise-free)
args: ["--duration", "101", "--controllers", "rclrc", "--seed", "3", "--noise-qd", "0.001"]
vary: {"--noise-seed": [11, 12, 13, 14, 15, 16, 17, 18, 19, 20]}
