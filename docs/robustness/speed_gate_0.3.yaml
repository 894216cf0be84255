# The data selection's speed gate raised from 0.05 to 0.3 rad/s (README Robustness, the Stribeck row):
# rclrc reproduce --no-plots --stribeck 1.5 --config docs/robustness/speed_gate_0.3.yaml
accept_min_speed: 0.3
