# Bias and spread of the estimate at q-dot noise 1e-3: Task 1 of seed 3, twenty independent noise streams,
# the previous default, the estimate at 100 s (README Robustness, "Bias or spread").
# rclrc sweep docs/robustness/noise_streams_seed3_1e-3.yaml --out OUT
# scripts/estimate_bias.py OUT --reference REF   (REF: rclrc reproduce --seed 3 --duration 100
#                                                 --controllers rclrc --no-plots --out REF, noise-free)
# The previous default (both remedies off; README "Bias or spread").
args: ["--duration", "100", "--controllers", "rclrc", "--seed", "3", "--noise-qd", "0.001",
       "--config", "docs/robustness/remedies_off.yaml"]
vary: {"--noise-seed": [11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30]}
