# The thesis' experiment suite in one grid: `aita sweep thesis.yaml` then
# `aita report runs/sweep-thesis`; the abstract-model scaling is `aita model` (configs/model.yaml).
# Each group sets what its experiment changes relative to default.yaml (experiment 1).
extends: default.yaml

# Statuses every 50 steps (5 s) instead of 10 keep 310 recorded runs affordable: the completion
# and squared-error metrics come from the per-step demand/supply and are not affected; the
# labour and perception series are sampled 5 times more coarsely.
# Snapshots every 500 steps (50 s) instead of 50: the metrics read only a run's last snapshot
# (its counters are cumulative); a replay shows the arena every 50 s.
record:
  status_every: 50
  snapshot_every: 500

sweep:
  seeds: [0, 1, 2, 3, 4]
  groups:
    # Experiment 1: completion of 150 resources, CAITA and DAITA over swarm sizes ...
    - {allocators: [caita, daita], robots: [10, 20, 30, 40, 50, 70, 100]}
    # ... and every allocator at 40 robots.
    - {allocators: [caita, daita, gta, psi, rnd, threshold], robots: [40]}
    # Experiment 2: robustness, 30,000 steps, foraging demand 25 + 7 every 500 steps.
    - allocators: [caita, daita, gta, psi, rnd, threshold]
      robots: [40]
      run.target_processed: [null]
      run.max_steps: [30000]
      demand.initial: [[25.0, 0.0, 0.0]]
      demand.increase: [7.0]
    # Experiment 3: nest processors leave at 20,000 and return at 40,000; 60,000 steps; +5 and +7.
    - allocators: [caita, daita]
      robots: [10, 20, 30, 40, 50]
      run.target_processed: [null]
      run.max_steps: [60000]
      demand.initial: [[25.0, 0.0, 0.0]]
      demand.increase: [5.0, 7.0]
      workforce.remove_at: [20000]
      workforce.return_at: [40000]
      workforce.remove_task: [nest_processing]
    # Noise sweep: experiment 1 at 40 robots.
    - {allocators: [caita, daita, gta, psi], robots: [40], radio.p_noise: [0.0, 0.7, 0.99]}
    # Range sweep: experiment 1 at 40 robots, no noise, DAITA.
    - {allocators: [daita], robots: [40], radio.p_noise: [0.0], radio.comm_range: [0.1, 0.5, 1.0, 5.0, 7.0, 13.0]}
