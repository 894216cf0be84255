# The same with the restart test armed (docs/payload.md, "Why the rule is off by default"):
# rclrc replay ../shared/data/real/panda_gaz2019_traj1.csv --robot panda --out OUT --config F
tau_d: 3
restart_threshold: 1e-3
