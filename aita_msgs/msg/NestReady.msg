# A nest process announces itself once every robot's report client has found its service;
# the world starts (and, after a nest outage, goes on) only on a sealed announcement of a new
# nest process.

# The step the nest waits to hear next: the last one it heard plus one (0 before it heard any).
uint32 step
# The run's seal (see WorldSensing).
uint8[32] seal
# The announcing nest process's PID (a respawned nest announces a new one).
uint32 pid
