# Range sweep: experiment 1 at 40 robots, no noise, DAITA, comm_range 0.1 to 13 m.
extends: exp1.yaml

run:
  allocator: daita

radio:
  p_noise: 0.0
  comm_range: 0.1

sweep:
  seeds: [0, 1, 2, 3, 4]
  groups:
    - {allocators: [daita], robots: [40], radio.comm_range: [0.1, 0.5, 1.0, 5.0, 7.0, 13.0]}
