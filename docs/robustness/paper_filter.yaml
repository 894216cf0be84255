# The paper's learning filter (L at α = 5), for the rows "remedy off".
filter_order: 1
alpha: 5
# The paper's law exactly: no row weights, no tracking correction (pinned off since both became the
# default in 37e77a7, so that this file gives the README's figures).
reversal_weight_speed: 0
tracking_qd_noise: 0
joint_weights: none  # measured before the per-joint weights became the default
