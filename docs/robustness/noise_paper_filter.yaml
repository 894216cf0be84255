# q̇ measurement noise with the paper's filter (L, α = 5); run from the repository root.
# rclrc sweep docs/robustness/noise_paper_filter.yaml --out OUT
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--config", "docs/robustness/paper_filter.yaml"]
vary: {"--noise-qd": [0, 0.001, 0.01], "--seed": [1, 2, 3, 4, 5]}
