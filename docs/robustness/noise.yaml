# q̇ measurement noise, default configuration (L² at α = 10, the auto reversal weights and tracking correction,
# the per-joint weights), five seeds each (README Robustness). Table: noise_sweep.csv.
# rclrc sweep docs/robustness/noise.yaml --out OUT
args: ["--duration", "150", "--controllers", "rclrc,clrc"]
vary: {"--noise-qd": [0, 0.001, 0.01], "--seed": [1, 2, 3, 4, 5]}
