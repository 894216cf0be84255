# Friction mismatch and saturation, default configuration, seed 1.
# rclrc sweep docs/robustness/conditions.yaml --out OUT   (and the variants in README, Robustness)
args: ["--duration", "150", "--controllers", "rclrc,clrc"]
vary: {"--tau-scale": [1, 0.5, 0.3, 0.2]}
