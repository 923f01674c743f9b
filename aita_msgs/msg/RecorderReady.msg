# The recorder announces itself once each of its readers has matched every publisher it
# records (the world's, the radio's, the nest's and every robot process's): the world starts
# only then (a reader that matched late still gets the first messages from the writers'
# histories: the recorded topics are transient local).

# Always 0 (the recorder is ready before the first step).
uint32 step
# The run's seal (see WorldSensing).
uint8[32] seal
# The recorder process's PID.
uint32 pid
