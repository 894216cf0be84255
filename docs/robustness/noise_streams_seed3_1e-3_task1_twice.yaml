# The same with twice the excitation: Task 1 again from 30 s (a 1e-9 kg payload, which changes nothing else) and a
# 60 s window (README Robustness, "The default"). REF: the same command as OUT's runs with --noise-qd 0.
# rclrc sweep docs/robustness/noise_streams_seed3_1e-3_task1_twice.yaml --out OUT
args: ["--duration", "101", "--controllers", "rclrc", "--seed", "3", "--noise-qd", "0.001", "--payload", "1e-9,0,0,0",
       "--payload-time", "30", "--config", "docs/robustness/tau_d_60.yaml"]
vary: {"--noise-seed": [11, 12, 13, 14, 15, 16, 17, 18, 19, 20]}
