# The simulation table of examples/simulate/README.md (issue 15) as a sweep:
# every bundled scenario with drones, the true actors straying 0, 0.5, 1
# and 2 m from their script, seeds 0-4, flown offline and replanned
# (receding) with each predictor, the view search at render scale 0.1, a
# 10-step horizon and no tick budget, so that every row is the same on any
# machine (560 simulations).
#
#     python -m vp4d.sweep examples/sweeps/simulate.yaml --out simulate.parquet
#
# The summary's realized mean view reward per scenario, deviation and run is
# the table's reward column (its mean over the seeds), and its collisions
# and actor safety violations are the table's sums over the seeds.
scenarios:
  - ../scenarios/split.yaml
  - ../scenarios/merge.yaml
  - ../scenarios/bottleneck.yaml
  - ../scenarios/corridor.yaml
  - ../scenarios/corridor-8.yaml
  - ../scenarios/forest.yaml
  - ../scenarios/large.yaml
planners: [view_search]
simulate:
  mode: [offline, receding]
  predictor: [observed, script, oracle]
  deviation: [0, 0.5, 1, 2]
  seeds: [0, 1, 2, 3, 4]
  budget_ms: [.inf]
