# A nest process announces itself once every robot's report client has found its service;
# the world starts (and, after a nest outage, goes on) only on a sealed announcement of a new
# nest process.

# Simulation step the nest last saw (0 before the first).
uint32 step
# The run's seal (see WorldSensing).
uint8[32] seal
# The announcing nest process's PID (a respawned nest announces a new one).
uint32 pid
