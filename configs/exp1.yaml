# Experiment 1, completion: collect, process and clean 150 resources as fast as possible.
# Foraging demand starts at 50 and grows by 5 every 500 steps. `aita run exp1.yaml` runs the
# first point of the grid; `aita sweep exp1.yaml` runs the whole grid.
extends: default.yaml

run:
  target_processed: 150
  max_steps: 30000

demand:
  initial: [50.0, 0.0, 0.0]
  increase: 5.0
  period: 500

# The grid: CAITA and DAITA over robot counts, and every allocator at 40 robots; 5 seeds each.
sweep:
  seeds: [0, 1, 2, 3, 4]
  groups:
    - {allocators: [caita, daita], robots: [10, 20, 30, 40, 50, 70, 100]}
    - {allocators: [caita, daita, gta, psi, rnd, threshold], robots: [40]}
