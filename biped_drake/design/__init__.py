"""Stage 3, gait design: the optimal step and its springs (section IV), the evaluator that checks
a Gait is physically realizable, the design-level energy, and the 3D gait built from a sagittal
one. Takes a config and the model; returns a `Gait` (and a `Gait3D`).

The front door is `optimize(config, method=...)`; one module per method behind it."""

from __future__ import annotations

from biped_drake.choices import METHODS


def optimize(config, *, method: str = "simultaneous", **options):
    """The optimal step of `config` by `method` (`METHODS`): simultaneous (`design.simultaneous`,
    every phase, K and the rest angles in one program, ZMP enforced) or paper (`design.paper_procedure`,
    section IV's K grid and phase-by-phase solve). `options` go to the method. Returns a
    `design.engine.StepSolution`; `design.engine.solution_gait` makes it a Gait."""
    if method == "simultaneous":
        from biped_drake.design.simultaneous import optimize_simultaneous

        return optimize_simultaneous(config, **options)
    if method == "paper":
        if config.optimization.swing == "powered":
            raise ValueError("method paper: optimization.swing: powered is solved by the simultaneous method")
        from biped_drake.design.paper_procedure import optimize_paper

        return optimize_paper(config, **options)
    raise ValueError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
