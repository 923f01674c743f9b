# Beyond the thesis: every allocator, the thesis' five and the new ones, on
# experiment 1 (steps to process 150 resources), experiment 2 (30,000 steps: squared error,
# distance, switches) and the noise sweep; 40 robots, 5 seeds, p_noise 0.3 unless swept.
# `aita sweep beyond.yaml --report`. The groups match configs/thesis.yaml point for point, so
# a finished thesis sweep's runs can be reused (see the README).
extends: default.yaml

# As in thesis.yaml: statuses every 50 steps keep the sweep affordable.
record:
  status_every: 50

sweep:
  seeds: [0, 1, 2, 3, 4]
  groups:
    - allocators: [caita, daita, gta, psi, rnd, threshold, cbaa, nest_auction, daita_sigmoid, daita_confirmed, daita_plus]
      robots: [40]
    - allocators: [caita, daita, gta, psi, rnd, threshold, cbaa, nest_auction, daita_sigmoid, daita_confirmed, daita_plus]
      robots: [40]
      run.target_processed: [null]
      run.max_steps: [30000]
      demand.initial: [[25.0, 0.0, 0.0]]
      demand.increase: [7.0]
    - allocators: [caita, daita, gta, psi, cbaa, nest_auction, daita_sigmoid, daita_confirmed, daita_plus]
      robots: [40]
      radio.p_noise: [0.0, 0.7, 0.99]
    # The thesis' third idea, a forager's memory of its last foraging point (a world option).
    - allocators: [daita, daita_plus]
      robots: [40]
      robot.forage_memory_steps: [600]
