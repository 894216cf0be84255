# The 1e-2 rows of noise_paper_filter.yaml alone (those runs were lost once); run from the repository root.
# rclrc sweep docs/robustness/noise_paper_filter_1e-2.yaml --out OUT
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--config", "docs/robustness/paper_filter.yaml"]
vary: {"--noise-qd": [0.01], "--seed": [1, 2, 3, 4, 5]}
