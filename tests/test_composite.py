"""The composite re-solve's evaluator loop (design.optimizer.composite.solve_composite_start): the optimizer's CoP
margin is widened by what the evaluator finds outside between knots, never the evaluator's check."""

import numpy as np
import pytest

from biped_drake.design.optimizer import composite as E


class FakeShooting:
    def __init__(self, margin):
        self.zmp_margin = margin
        self.margins_solved = []


def test_cop_margin_widens_by_the_evaluators_shortfall_and_is_restored(monkeypatch):
    base = 0.001
    st = FakeShooting(base)
    shortfalls = iter([(4.9e-4, "semi-active, DSP2 left"), (1e-4, "powered, DSP2 left"), (0.0, "")])
    sol = lambda: E.StepSolution(st, np.zeros(3), 1.0, {}, 0.0, "")  # noqa: E731

    def solve_all(st_, x, *, solver, enforce_zmp):
        st_.margins_solved.append(st_.zmp_margin)
        return x, sol(), 1

    monkeypatch.setattr(E, "solve_all_parameters", solve_all)
    monkeypatch.setattr(E, "evaluator_cop_shortfall", lambda models, st_, m: next(shortfalls))
    monkeypatch.setattr(E, "solution_at", lambda st_, x: sol())
    m, evaluations, margin = E.solve_composite_start(
        None, st, np.zeros(3), solver="snopt", log=lambda s: None, label="t"
    )
    # first solve at the config's margin, then each round adds the shortfall plus the config's margin
    expected = [base, base + 4.9e-4 + base, base + 4.9e-4 + base + 1e-4 + base]
    assert st.margins_solved == pytest.approx(expected), f"CoP margins solved {st.margins_solved}, not {expected}"
    assert margin == pytest.approx(expected[-1]), "the margin reported is not the last one solved"
    assert st.zmp_margin == base, "the shooting's CoP margin is not restored after the composite start"
    assert evaluations == 3


def test_an_infeasible_solve_stops_the_margin_loop(monkeypatch):
    st = FakeShooting(0.001)
    monkeypatch.setattr(
        E,
        "solve_all_parameters",
        lambda st_, x, **kw: (x, E.StepSolution(st_, x, 1.0, {}, 0.05, "DSP1: left friction"), 1),
    )
    monkeypatch.setattr(E, "evaluator_cop_shortfall", lambda *a: pytest.fail("evaluated an infeasible solve"))
    monkeypatch.setattr(E, "solution_at", lambda st_, x: E.StepSolution(st_, x, 1.0, {}, 0.05, "DSP1: left friction"))
    m, _, margin = E.solve_composite_start(None, st, np.zeros(3), solver="snopt", log=lambda s: None, label="t")
    assert margin == 0.001 and m.violation == 0.05
