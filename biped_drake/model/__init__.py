"""Stage 1, the model: the URDF made from the config, its plant and what the URDF cannot say (springs, damping, gear
friction, contact), the postures and statics on it, the motors, and eq. (2) on the Drake plant.
Takes a config; imports only `config` and `io`."""
