# The thesis' own simulation program, as far as this platform reproduces it: every mechanism in
# which that program differs from the default model switched on (stage holds and waits, the
# random-walk search, the return to the last pick-up point, marker drop points, the start at
# home, DAITA's own-status messages, CAITA's reporting rule, GTA never idle, PSI's start, AITA's
# uncapped potentials and its tie rule). Experiment 1: foraging demand 50, +5 every 500 steps,
# 150 resources processed. The thesis' analysis labels its experiment-1 data "50:7": run that
# schedule with --set demand.increase=7 (the README says why both exist).
# `aita run thesis_code.yaml --allocator rnd`; `aita sweep thesis_code.yaml --report` runs
# experiments 1 and 2 for every thesis allocator at 40 robots, 5 seeds.
extends: default.yaml

run:
  target_processed: 150
  # Stages that wait and a slow search make every run longer than the default model's.
  max_steps: 60000

demand:
  initial: [50.0, 0.0, 0.0]
  increase: 5.0
  period: 500

robot:
  start: home
  search: random_walk
  return_to_pickup: true
  drop_point: marker

stages:
  drop_wait: [[50, 150], [50, 100], [50, 50]]
  pick_hold: [0, 200, 0]

aita:
  potential_rule: uncapped
  feedback: {lack_at_zero: true}

record:
  status_every: 50

allocators:
  caita: {report_interval: 1, timer_from: attempt}
  daita: {gossip: own_status, accept_window: 40, round_period: 1, rounds_while_carrying: true, gone_after: 150}
  rnd: {period: 601}
  gta: {never_idle: true}
  psi: {start: forager, moves_while_carrying: true}

sweep:
  seeds: [0, 1, 2, 3, 4]
  groups:
    # Experiment 1: completion.
    - {allocators: [caita, daita, gta, psi, rnd, threshold], robots: [40]}
    # Experiment 2: robustness, 30,000 steps from a foraging demand of 25, +7 every 500 steps.
    - allocators: [caita, daita, gta, psi, rnd, threshold]
      robots: [40]
      run.target_processed: [null]
      run.max_steps: [30000]
      demand.initial: [[25.0, 0.0, 0.0]]
      demand.increase: [7.0]
