"""Stage 4, simulation: the diagram (schedule, reference, PD + feedforward, semi-active selector,
motor drives, plant) and the walk. Takes a `Gait` (and a `Gait3D` for 3D), never designs one;
returns a `WalkingLog`. Imports config, io, model and the Gait artifacts only."""
