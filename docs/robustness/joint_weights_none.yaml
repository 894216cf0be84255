# The default before the per-joint row weights (37e77a7 to b084762): the same with joint_weights: none
# (README Robustness, "Per-joint weights"; its figures are reproduced bit for bit by this file).
# rclrc reproduce --config docs/robustness/joint_weights_none.yaml [CONDITION]
joint_weights: none
