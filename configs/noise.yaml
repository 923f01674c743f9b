# Noise sweep: experiment 1 at 40 robots with p_noise 0, 0.3, 0.7 and 0.99.
extends: exp1.yaml

radio:
  p_noise: 0.0

sweep:
  seeds: [0, 1, 2, 3, 4]
  groups:
    - {allocators: [caita, daita, gta, psi], robots: [40], radio.p_noise: [0.0, 0.3, 0.7, 0.99]}
