# The default scenario and the home of every default value of the platform.
# Other configs `extends:` this file and override what differs. Keys are documented where set.

# AITA, shared by CAITA (the nest runs it), DAITA and the abstract model.
aita:
  # corrected: rho = min(rho + 1, 3) on lack (default); paper_literal: the printed max(rho + 1, 3),
  # which leaves a robot whose coin failed stuck above 3 (the thesis' stuck robot).
  potential_rule: corrected
  # A task is a candidate when its potential reaches this (two-bit potentials: 3).
  potential_max: 3
  # RESTING robot with candidates joins one with this probability (paper: 1/2).
  p_join: 0.5
  # FIRST_RESERVE on lack goes to TEMP_WORKER with this probability, else SECOND_RESERVE (paper: 1/2).
  p_reserve_to_temp: 0.5
  feedback:
    # exact: sign of the deficit; threshold: a coin flip within gamma of zero; sigmoid: P(lack) = 1/(1+exp(-lam q)).
    kind: exact
    # Tie rule. false: LACK iff q > 0 (settles at d-1..d); true: LACK iff q >= 0 (d..d+1, the thesis code).
    lack_at_zero: false
    # Half-width of the threshold noise band, in units of demand.
    gamma: 1.0
    # Steepness of the sigmoid feedback.
    lam: 0.5

# Per-allocator settings; the run's allocator is chosen by name.
allocators:
  caita:
    # A robot not heard from the nest for this many steps walks home to report (thesis: 600).
    report_period: 600
    # Minimum steps between two reports of a robot staying in the dump area.
    report_interval: 5
  daita:
    # Steps between two AITA rounds of a robot (gossip needs a few steps to spread news).
    round_period: 10
  rnd:
    # A free robot draws a new uniformly random task every this many steps (thesis: 600).
    period: 600
  gta:
    # herd: every free robot to argmax(demand), as the thesis did; sequential: one by one to argmax(d - w).
    variant: herd
  psi:
    # Which constants: author (Zahadat & Schmickl 2016) or thesis.
    preset: thesis
    author: {delta: 1.0, phi: 0.3, x_min: 0.0, x_max: 1024.0}
    thesis: {delta: 25.0, phi: 7.5, x_min: 0.0, x_max: 512.0}
    # Demands are mapped to 1..demand_levels: ceil(d / max(d) * levels), 1 if d <= 1.
    demand_levels: 20
  threshold:
    # fixed thresholds, or reinforced (lowered while working a task, raised otherwise).
    thresholds: fixed
    theta_initial: 5.0
    theta_min: 1.0
    theta_max: 20.0
    # Reinforcement: threshold drop per step on the task worked, rise per step on the others.
    learn: 0.05
    forget: 0.01
    # A working, free robot quits with this probability per step.
    p_quit: 0.005
