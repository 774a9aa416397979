"""Stage 5, analysis: the metrics of a `WalkingLog` (energy, C_et, ZMP), the reports and figures,
and the energy study that composes the stages over readings."""
