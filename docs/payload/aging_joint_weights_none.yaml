# Aging alone (aging.yaml) without the per-joint row weights, the previous default's row (docs/payload.md):
# rclrc reproduce --payload 1.5,0,0,0.1 --payload-time 100 --duration 200 --controllers rclrc --no-plots --config F
expiry_rate: 0.05
joint_weights: none
