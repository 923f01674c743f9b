# Cornejo's abstract model (`aita model`): no arena, no radio; every robot one AITA round per step.
# AITA's own settings come from default.yaml; `aita model` options override this section.
extends: default.yaml

model:
  # Colony sizes to run.
  robots: [50, 100, 1000, 10000]
  # Demand per task [foraging, nest processing, cleaning], in robots' worth of work.
  demand: [10, 20, 15]
  # Rounds per run; a run that has not converged by then reports null.
  rounds: 500
  # Runs per colony size, with seeds first_seed, first_seed + 1, ...
  seeds: 5
  first_seed: 0
  # Optional demand step: at round step_at the demand becomes demand_after.
  step_at: null
  demand_after: null
  # Optional schedule instead: a list of [round, [d0, d1, d2]].
  schedule: []
  # Optional removal of a fraction of the workers at a round.
  remove_at: null
  remove_fraction: 0.5
  # Act only on two agreeing feedback samples (noise-tolerant variant) instead of one.
  confirmed: false
  convergence:
    # Converged: every task within max(tolerance_min, tolerance_fraction * d) for `window` rounds.
    window: 20
    tolerance_fraction: 0.1
    tolerance_min: 1.0
