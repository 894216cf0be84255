# The paper's learning filter (L at α = 5), for the rows "remedy off".
filter_order: 1
alpha: 5
