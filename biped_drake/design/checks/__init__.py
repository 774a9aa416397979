"""The checks of a designed gait, independent of the optimizer: the evaluator (`evaluate`, the
sagittal step on a fine grid, both modes), the 3D evaluator (`evaluate_3d`) and the design-level
energy per joint and cause (`energy`)."""
