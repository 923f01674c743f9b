# The default scenario and the home of every default value of the platform: experiment 1
# (collect, process and clean 150 resources) with 40 robots under DAITA, p_noise 0.3.
# Other configs `extends:` this file and override what differs. Keys are documented where set.

run:
  # Allocator, by name: caita, daita, gta, psi, rnd, threshold.
  allocator: daita
  robots: 40
  seed: 0
  # Hard stop, in steps.
  max_steps: 30000
  # Stop once this many resources are fully processed (null: run max_steps).
  target_processed: 150
  # Simulated seconds per step.
  dt: 0.1
  # Steps without news after which a robot no longer counts as supply (thesis: 2000).
  gone_after: 2000

demand:
  # Initial demand per task [foraging, nest processing, cleaning].
  initial: [50.0, 0.0, 0.0]
  # Foraging demand grows by `increase` every `period` steps.
  increase: 5.0
  period: 500

arena:
  # A closed box, x in [-width/2, width/2], y in [-height/2, height/2] (metres).
  width: 10.0
  height: 7.0
  # Nest areas are squares of this side, given by their lower-left corners.
  area_size: 1.4
  dump: [-2.1, -3.0]
  transit: [-0.7, -3.0]
  waste: [3.6, 2.1]
  # Raw resources placed uniformly in the foraging area at the start.
  resources: 2000
  # Multiplies every length above (benchmarks grow the arena with the swarm).
  scale: 1.0

robot:
  # Thymio II: disc radius, wheel base (m), top speed (m/s).
  radius: 0.056
  wheel_base: 0.095
  max_speed: 0.2
  # Proximity sensors' range (m) and whether robots steer away from what they sense.
  sensor_range: 0.14
  avoidance: true
  # Ground sensor: a resource is picked when the robot's centre passes within this distance (m).
  pickup_radius: 0.05
  # Steering: turn rate per radian of heading error (1/s); weight of avoidance against the goal.
  turn_gain: 4.0
  avoid_gain: 1.5
  # Wandering: a waypoint is replaced when reached (m) or after this many steps.
  waypoint_reached: 0.1
  waypoint_timeout: 400
  # Rounds of pushing overlapping robots apart per step.
  contact_passes: 4
  # Memory of the last foraging point (the thesis' future work): a forager that picked up a raw
  # resource within forage_memory_steps steps searches within forage_memory_radius metres of
  # that point instead of anywhere. 0: no memory (the thesis' robots).
  forage_memory_steps: 0
  forage_memory_radius: 1.0
  # Where robots start: forage (anywhere in the foraging area) or home (the dump area, as in the
  # thesis' program).
  start: forage
  # How a forager searches: waypoints (straight to random points of the foraging area) or
  # random_walk (the thesis' random wheel speeds: random_walk_speed m/s, turning up to
  # random_walk_turn radians per step; 0.1 m/s is its ~0.01 m per step; the turn is this
  # platform's choice, the thesis gives no number).
  search: waypoints
  random_walk_speed: 0.1
  random_walk_turn: 0.5
  # A forager that dropped a raw resource drives back to where it picked it up, then searches
  # (the thesis' program).
  return_to_pickup: false
  # Where a carrier drops: random (a random point of the next area, reached) or marker (anywhere
  # in the next area, steering to its centre, the thesis' fixed marker points).
  drop_point: random

# How long each stage of a resource's way waits, per task [foraging, nest processing, cleaning].
stages:
  # Steps a carrier waits at its drop point before the resource counts as dropped, each task a
  # range [low, high] drawn uniformly ([0, 0]: at once). The thesis' program: [[50, 150],
  # [50, 100], [50, 50]].
  drop_wait: [[0, 0], [0, 0], [0, 0]]
  # Steps a robot holds a resource where it picked it up before carrying it off (the thesis'
  # nest processors: 200).
  pick_hold: [0, 0, 0]

radio:
  # Probability that a transmission is lost (experiments: 0.3).
  p_noise: 0.3
  # A broadcast reaches only robots within this distance (13 m covers the whole arena).
  comm_range: 13.0
  # Packets a robot can receive per step.
  capacity: 1
  # How a step of broadcasts is drawn: pairs (each sender-receiver pair in range draws its loss
  # and its priority for the receiver's one packet) or receivers (each receiver draws how many
  # of its senders in range it lost and which one it keeps: the same distribution, different
  # draws, a distance check a pair instead of two draws: the radio's step 4.2-4.6x faster at 1,000
  # and 10,000 robots, DAITA's own-status step at 1,000 robots 7.3 -> 2.2 us a robot).
  draws: pairs

workforce:
  # Robots leave at remove_at (after dropping their load) and come back at return_at:
  # those working on remove_task (foraging, nest_processing, cleaning), or the first remove_count.
  remove_at: null
  return_at: null
  remove_task: null
  remove_count: null

faults:
  # Robots (ids) that break down at fail_at: they stand still and never answer again.
  fail_at: null
  fail_robots: []
  # Step the nest goes down (ROS engine: its process is SIGKILLed): reports are lost, CAITA
  # robots keep their last assignment. null: never.
  nest_down_at: null
  # Step the nest is back (ROS engine: the launcher respawns it) with an empty table. null: never.
  nest_up_at: null

record:
  # Steps between two recorded robot statuses, and between two world snapshots.
  status_every: 10
  snapshot_every: 50
  # In-process engine: steps whose messages are kept and then serialised and written together
  # (faster than one at a time; the bag's bytes are the same).
  batch_steps: 100
  # In-process engine: who serialises and writes the batches. "process": a writer process of
  # its own, beside the stepping (measured on two cores: a recorded run steps at 54-66 % of its
  # unrecorded speed, against 35-48 % inline); "inline": the stepping process itself, between
  # steps (what `aita sweep` uses: its workers already fill the cores). The bag is the same.
  writer: process

ros:
  # Robot processes per host in the ROS engine, the host's robots spread evenly over them (a
  # robot the fault schedule kills gets one of its own besides). Messages between processes are
  # what a step costs (each process adds a statuses message and a reader of the sensing and of
  # the delivery), and two cores serve two busy robot processes best: measured here, DAITA at
  # 100 robots 34 steps/s in five processes of 20, 42 in three, 49-52 in two, 46 in one.
  robot_processes_per_host: 2
  # ... but each process hosts at least this many robots (a host with fewer runs them all in
  # one). DAITA, CPU of all processes per step, one process / two: at 40 robots 9.1-9.2 / 12.6-
  # 14.4 ms; at 70 13.9-15.6 / 14.9-15.3 (the same wall time); at 100 21.8 / 22.9, and two
  # processes of 50 finish sooner there (2,000 steps in 25 s against 30).
  min_robots_per_process: 50
  # Seconds the world waits for a robot's assignment before marking it unresponsive (it stands
  # still and stops counting as supply; it is readmitted as soon as it answers a step in time).
  step_timeout_s: 5.0
  # Seconds of silence after which the world sends a step's sensing again to the robots that
  # have not answered (a flood or a slow process can evict a sample from a reader's history).
  resend_s: 0.5
  # Seconds to wait for the node graph to come up.
  startup_timeout_s: 60.0
  # Steps between two frames on /world/poses and /world/markers (RViz, Foxglove).
  viewer_every: 10
  # Seconds between two samples of each node process's resident memory (RUN/logs/memory.csv).
  memory_sample_s: 5.0
  # Steps of input (sensing, inbox) a robot node buffers ahead; older input is dropped and
  # counted, so a robot that fell behind or stopped cannot grow without bound.
  pending_steps: 32
  # Seconds a robot waits for the nest's reply to a report before treating it as lost
  # (shorter than step_timeout_s).
  report_timeout_s: 2.0
  # Restart the nest process if it dies outside a scheduled outage (faults.nest_down_at).
  respawn_nest: true
  # Steps per topic the recorder remembers to drop duplicates (bounded memory; a replay older
  # than this would be recorded twice).
  duplicate_window: 256
  # Robot processes on other hosts: null (every process here), or what `aita run --hosts
  # HOSTS.yaml` reads: {self: {address: A}, hosts: [{name, address, launch, robots, bin}]}.
  hosts: null

# AITA, shared by CAITA (the nest runs it), DAITA and the abstract model.
aita:
  # corrected: rho = min(rho + 1, 3) on lack (default); paper_literal: the printed max(rho + 1, 3),
  # which leaves a robot whose coin failed stuck above 3 (the thesis' stuck robot); uncapped:
  # rho + 1 without a cap, a candidate at rho >= 3 (the thesis' program).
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

# Per-allocator settings; the run's allocator is chosen by name. Each may set gone_after, the
# steps without news after which a robot no longer counts as supply (null: run.gone_after).
allocators:
  caita:
    gone_after: null
    # A robot not heard from the nest for this many steps walks home to report (thesis: 600).
    report_period: 600
    # Minimum steps between two reports of a robot staying in the dump area (thesis: 1).
    report_interval: 5
    # The walk-home timer counts from the last reply (contact) or the last report sent (attempt,
    # the thesis' program).
    timer_from: contact
  daita:
    gone_after: null
    # Steps between two AITA rounds of a robot (gossip needs a few steps to spread news).
    round_period: 10
    # What a packet carries: table (the sender's memory of the whole swarm) or own_status (only
    # the sender's own task, state and work: the thesis' program).
    gossip: table
    # own_status: a receiver takes a given sender at most once per window of accept_window ..
    # accept_window + N steps (the thesis: 40 .. N + 40).
    accept_window: 40
    # Carriers run their AITA rounds too (the thesis' program).
    rounds_while_carrying: false
  daita_sigmoid:
    gone_after: null
    # DAITA with sigmoid feedback: P(LACK) = 1 / (1 + exp(-lam q)) of the believed deficit q.
    round_period: 10
    gossip: table
    accept_window: 40
    rounds_while_carrying: false
    aita: {feedback: {kind: sigmoid, lam: 1.0}}
  daita_confirmed:
    gone_after: null
    # DAITA that joins, climbs, steps down or leaves only on two agreeing feedback samples.
    round_period: 10
    gossip: table
    accept_window: 40
    rounds_while_carrying: false
    aita: {feedback: {kind: sigmoid, lam: 1.0}}
  daita_plus:
    gone_after: null
    # DAITA with the thesis' future-work ideas. reassign_every: every N steps all free robots
    # rest and are reassigned from scratch (null: never); idle_random: a resting robot that
    # believes every task satisfied takes a random task instead of idling.
    round_period: 10
    gossip: table
    accept_window: 40
    rounds_while_carrying: false
    reassign_every: 3000
    idle_random: true
  cbaa:
    gone_after: null
    # Consensus-based auction on units of demand: bids are delivered units on the task (plus
    # stickiness for the held one); a round every round_period steps.
    round_period: 10
    stickiness: 2.0
    # What a packet carries: table (the sender's whole table) or own_status (its own entry only:
    # news spreads only first-hand, and a step's cost does not grow with the swarm).
    gossip: table
  nest_auction:
    gone_after: null
    # MURDOCH-style nest auction: CAITA's reporting, contracts renewed by reports.
    report_period: 600
    report_interval: 5
    timer_from: contact
    # Steps a contract lasts unless renewed (longer than report_period).
    contract_steps: 900
  rnd:
    gone_after: null
    # A free robot draws a new uniformly random task every this many steps (thesis: 600).
    period: 600
  gta:
    gone_after: null
    # herd: every free robot to argmax(demand), as the thesis did; sequential: one by one to argmax(d - w).
    variant: herd
    # herd only: take the most demanded task even when no demand is believed left (the thesis).
    never_idle: false
    # What a packet carries: table (the sender's whole table) or own_status (its own entry only:
    # news spreads only first-hand, and a step's cost does not grow with the swarm).
    gossip: table
  psi:
    gone_after: null
    # Which constants: author (Zahadat & Schmickl 2016) or thesis.
    preset: thesis
    author: {delta: 1.0, phi: 0.3, x_min: 0.0, x_max: 1024.0}
    thesis: {delta: 25.0, phi: 7.5, x_min: 0.0, x_max: 512.0}
    # Demands are mapped to 1..demand_levels: ceil(d / max(d) * levels), 1 if d <= 1.
    demand_levels: 20
    # uniform: ages spread over the range at the start; forager: every robot at start_x between
    # start_low and start_high (the thesis' program: 2 between 1 and 511, all foragers).
    start: uniform
    start_x: 2.0
    start_low: 1.0
    start_high: 511.0
    # The age moves on while a robot carries (the thesis' program; the new task is taken after
    # the drop, as the world keeps a carrier's activity).
    moves_while_carrying: false
    # What a packet carries: table (the sender's whole table) or own_status (its own entry only:
    # news spreads only first-hand, and a step's cost does not grow with the swarm).
    gossip: table
  threshold:
    gone_after: null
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
    # What a packet carries: table (the sender's whole table) or own_status (its own entry only:
    # news spreads only first-hand, and a step's cost does not grow with the swarm).
    gossip: table
