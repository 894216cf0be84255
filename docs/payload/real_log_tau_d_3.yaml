# The real-log replay with a 3 s window (docs/payload.md, "Why the rule is off by default"):
# rclrc replay ../shared/data/real/panda_gaz2019_traj1.csv --robot panda --out OUT --config F
tau_d: 3
