# Experiment 2, robustness: run 30,000 steps (no completion target).
# Foraging demand starts at 25 and grows by 7 every 500 steps; every allocator at 40 robots.
extends: default.yaml

run:
  target_processed: null
  max_steps: 30000

demand:
  initial: [25.0, 0.0, 0.0]
  increase: 7.0
  period: 500

sweep:
  seeds: [0, 1, 2, 3, 4]
  groups:
    - {allocators: [caita, daita, gta, psi, rnd, threshold], robots: [40]}
