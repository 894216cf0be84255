# The paper's filter with the q̇-noise compensation at 1e-2 rad/s (remedy 2 alone), five seeds (README, Robustness).
# rclrc sweep docs/robustness/noise_paper_filter_compensated.yaml --out OUT   (run from the repository root)
args: ["--duration", "150", "--controllers", "rclrc,clrc", "--noise-qd", "0.01", "--config", "docs/robustness/paper_filter_qd_noise_1e-2.yaml"]
vary: {"--seed": [1, 2, 3, 4, 5]}
