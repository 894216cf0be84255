# Bias and spread of the estimate at q-dot noise 1e-3 with the default before the per-joint weights (37e77a7;
# joint_weights: none): Task 1 of seed 3, ten independent noise streams, the estimate at 100 s
# (docs/robustness.md, "The default").
# rclrc sweep docs/robustness/noise_streams_seed3_1e-3_default.yaml --out OUT
# scripts/estimate_bias.py OUT --reference REF   (REF: rclrc reproduce --seed 3 --duration 101
#                                                 --controllers rclrc --no-plots --config
#                                                 docs/robustness/joint_weights_none.yaml --out REF, noise-free)
args: ["--duration", "101", "--controllers", "rclrc", "--seed", "3", "--noise-qd", "0.001",
       "--config", "docs/robustness/joint_weights_none.yaml"]
vary: {"--noise-seed": [11, 12, 13, 14, 15, 16, 17, 18, 19, 20]}
