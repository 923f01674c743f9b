# Experiment 3, workforce: the robots that are nest processors at step 20,000 leave (after
# dropping what they carry) and come back at step 40,000; the run stops at 60,000.
# Foraging demand starts at 25 and grows by 5 (the +7 variant is a grid axis).
extends: default.yaml

run:
  target_processed: null
  max_steps: 60000

demand:
  initial: [25.0, 0.0, 0.0]
  increase: 5.0
  period: 500

workforce:
  remove_at: 20000
  return_at: 40000
  remove_task: nest_processing
  remove_count: null

sweep:
  seeds: [0, 1, 2, 3, 4]
  groups:
    - {allocators: [caita, daita], robots: [10, 20, 30, 40, 50], demand.increase: [5.0, 7.0]}
