# Table 3.2 of the thesis as a sweep: the five GreedyPerspectives scenarios,
# the sequential planner without and with inter-robot constraints at each of
# the 10 start configurations of their starts.csv, and the formation
# baseline at the files' own starts (105 plans).
#
#     python -m vp4d.sweep examples/sweeps/table-3.2.yaml --out table-3.2.parquet
#
# mean_view_reward_per_drone is the table's figure, and the summary's mean
# and spread per scenario and planner are its columns: vp4d reproduce
# table-3.2 prints the same. One exception: the table divides Forest's
# formation (three drones) by the sequential team's two, the sweep by its
# own three. The corpus is the one beside this checkout (../shared); point
# the paths elsewhere for another copy.
scenarios:
  - path: ../../../shared/corpus/greedy-perspectives/*/seq.yaml
    starts: all
    planners: [sequential_unconstrained, sequential]
  - path: ../../../shared/corpus/greedy-perspectives/*/form.yaml
    planners: [formation]
