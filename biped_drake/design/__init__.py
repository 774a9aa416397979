"""Stage 3, gait design: the optimal step and its springs (section IV), the evaluator that checks
a Gait is physically realizable, the design-level energy, and the 3D gait built from a sagittal
one. Takes a config and the model; returns a `Gait` (and a `Gait3D`).

Four parts, data flowing one way (tests/test_layout.py): `batched` (the batched rigid-body model
the optimizer evaluates), `checks` (the evaluators and the design-level energy), `optimizer` (on
`batched`, checking its answers with `checks`) and `frontal` (the 3D gait builder, checked by
`checks`). The front door is `optimize(config, method=...)`; one module per method behind it."""

from __future__ import annotations

from biped_drake.choices import METHODS


def optimize(config, *, method: str = "simultaneous", **options):
    """The optimal step of `config` by `method` (`METHODS`): simultaneous
    (`optimizer.simultaneous`: every phase, K and the rest angles in one program, ZMP enforced) or
    paper (`optimizer.paper_procedure`: section IV's K grid and phase-by-phase solve). `options` go
    to the method. Returns an `optimizer.step_models.StepSolution`; `optimizer.solution.solution_gait`
    makes it a Gait."""
    if method == "simultaneous":
        from biped_drake.design.optimizer.simultaneous import optimize_simultaneous

        return optimize_simultaneous(config, **options)
    if method == "paper":
        if config.optimization.swing == "powered":
            raise ValueError("method paper: optimization.swing: powered is solved by the simultaneous method")
        from biped_drake.design.optimizer.paper_procedure import optimize_paper

        return optimize_paper(config, **options)
    raise ValueError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
