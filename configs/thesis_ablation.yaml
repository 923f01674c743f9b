# What each mechanism of the thesis' program does on its own: the default model for every thesis
# allocator (experiments 1 and 2, the side configs/thesis_code.yaml is compared with), and
# experiment 1 for RND and DAITA with one mechanism switched on at a time. 40 robots, 5 seeds.
# `aita sweep thesis_ablation.yaml --report`; the README's thesis-profile tables come from it
# and from `aita sweep thesis_code.yaml`.
extends: exp1.yaml

record:
  status_every: 50

sweep:
  seeds: [0, 1, 2, 3, 4]
  groups:
    # The default model: experiment 1 ...
    - {allocators: [caita, daita, gta, psi, rnd, threshold], robots: [40]}
    # ... and experiment 2.
    - allocators: [caita, daita, gta, psi, rnd, threshold]
      robots: [40]
      run.target_processed: [null]
      run.max_steps: [30000]
      demand.initial: [[25.0, 0.0, 0.0]]
      demand.increase: [7.0]
    # World mechanisms, one at a time.
    - {allocators: [rnd, daita], robots: [40], stages.drop_wait: [[[50, 150], [50, 100], [50, 50]]]}
    - {allocators: [rnd, daita], robots: [40], stages.pick_hold: [[0, 200, 0]]}
    - {allocators: [rnd, daita], robots: [40], robot.search: [random_walk]}
    - {allocators: [rnd, daita], robots: [40], robot.return_to_pickup: [true]}
    - {allocators: [rnd, daita], robots: [40], robot.drop_point: [marker]}
    - {allocators: [rnd, daita], robots: [40], robot.start: [home]}
    # Allocator mechanisms.
    - {allocators: [rnd], robots: [40], allocators.rnd.period: [601]}
    - {allocators: [daita], robots: [40], aita.feedback.lack_at_zero: [true]}
    - {allocators: [daita], robots: [40], aita.potential_rule: [uncapped]}
    - allocators: [daita]
      robots: [40]
      allocators.daita.gossip: [own_status]
      allocators.daita.round_period: [1]
      allocators.daita.rounds_while_carrying: [true]
      allocators.daita.gone_after: [150]
