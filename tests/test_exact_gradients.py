"""Exact gradients (design.exact): the traced model's values are the batched numpy model's, and its
forward-mode Jacobian matches central differences of the numpy model, row by named row."""

import numpy as np
import pytest

from biped_drake.design.engine import PHASES, Engine, load_warm_start

WARM = "configs/warm_starts/paper_linear.yaml"


@pytest.fixture(scope="module")
def step(config):
    from pathlib import Path

    eng = Engine(config)
    ws = load_warm_start(Path(__file__).resolve().parent.parent / WARM)
    st = eng.shooting(eng.springs("linear"), ws["durations_s"], free_rest_angles=True)
    rng = np.random.default_rng(5)
    x = np.asarray(ws["parameters"], float)
    return st, x + 0.01 * rng.standard_normal(x.size)  # off the optimum: no constraint sits on its bound


def test_exact_values_equal_the_batched_model(step):
    """J per phase and every constraint from the JAX trace (its swing rollout a lax.scan, the
    numpy path's a numba kernel) against the numpy model, within 1e-11 of each row's scale
    (measured: 1e-13)."""
    st, x = step
    J, G, _, _, names = st.outputs(x[None])
    J_phases, g, _, _ = st.exact_step()(x)
    assert abs(J_phases.sum() - J[0]) <= 1e-11 * J[0], f"J: exact {J_phases.sum()} against numpy {J[0]}"
    err = np.abs(g - G[0]) / (1.0 + np.abs(G[0]))
    i = int(np.argmax(err))
    assert err[i] < 1e-11, f"constraint '{names[i]}' (row {i}): exact {g[i]} against numpy {G[0, i]}"


def test_exact_jacobian_matches_central_differences(step):
    """dJ/dx and dg/dx against central differences (step 1e-5) of the numpy model, within 1e-7
    of each row's scale: measured 9e-9 at step 1e-5 and 9e-7 at 1e-4, the h^2 of their truncation
    error; a wrong chain rule is off by O(1)."""
    st, x = step
    n = x.size
    h = 1e-5
    X = np.vstack([x + h * np.eye(n), x - h * np.eye(n)])
    J, G, _, _, names = st.outputs(X)
    dJ_cd = (J[:n] - J[n:]) / (2 * h)
    dG_cd = ((G[:n] - G[n:]) / (2 * h)).T
    _, _, dJ, dG = st.exact_step()(x)
    scale = 1.0 + np.max(np.abs(dJ_cd))
    err_J = np.abs(dJ.sum(axis=0) - dJ_cd) / scale
    j = int(np.argmax(err_J))
    assert err_J[j] < 1e-7, f"dJ/dx[{j}]: exact {dJ.sum(axis=0)[j]} against central {dJ_cd[j]}"
    err = np.abs(dG - dG_cd) / (1.0 + np.max(np.abs(dG_cd), axis=1, keepdims=True))
    i, k = np.unravel_index(int(np.argmax(err)), err.shape)
    assert err[i, k] < 1e-7, (
        f"d '{names[i]}' (row {i}) / dx[{k}]: exact {dG[i, k]} against central {dG_cd[i, k]} ({err[i, k]:.1e})"
    )


def test_cost_per_phase_is_named(step):
    """The exact program's J comes per phase, in the order the optimizer's cost_phases names."""
    st, x = step
    J_phases, _, _, _ = st.exact_step()(x)
    phases = st.phases(x[None])
    for name, value, ph in zip(PHASES, J_phases, phases):
        e = st.cost_rate(ph)[0]
        ref = float(np.sum(0.5 * (e[1:] + e[:-1]) * np.diff(ph.time)))
        assert ph.name == name and abs(value - ref) <= 1e-9 * (1 + ref), f"{name}: exact {value} against {ref}"


def test_each_phase_depends_only_on_its_columns(step):
    """The exact program carries each phase's tangents along `phase_columns` only, and the batched
    model computes a phase once per distinct row of them: a column outside a phase's set must leave
    that phase's arrays unchanged. Each perturbed point is its own batch of one (no row sharing);
    DSP2 starts from DSP1's end, which the t4 state fixes (the bumps vanish at s = 1)."""
    from biped_drake.design.exact import FIELDS

    st, x = step
    base = st.phases(x[None])
    columns = st.phase_columns()
    for k in range(x.size):
        xk = x.copy()
        xk[k] += 0.05
        for ph, ref in zip(st.phases(xk[None]), base):
            if k in columns[ph.name]:
                continue
            for f in FIELDS:
                a, b = getattr(ph, f), getattr(ref, f)
                if a is None:
                    continue
                err = float(np.max(np.abs(a - b)))
                assert err <= 1e-12, f"{ph.name}.{f} moved by {err:.1e} with column {k}, outside its phase_columns"


def test_a_phase_does_depend_on_its_columns(step):
    """The converse, so that the test above can fail: every column of a phase's set moves it."""
    st, x = step
    base = st.phases(x[None])
    columns = st.phase_columns()
    for i, ref in enumerate(base):
        for k in columns[ref.name]:
            xk = x.copy()
            xk[k] += 0.05
            ph = st.phases(xk[None])[i]
            assert np.max(np.abs(ph.tau - ref.tau)) > 1e-9, f"{ref.name}: column {k} leaves its torques unchanged"


def test_a_second_program_of_the_step_is_loaded_not_traced(step, monkeypatch):
    """The traced and lowered programs are stored (`jax.export`): a second ExactStep of the same
    step loads them without tracing (the passes must not be called) and gives the same numbers."""
    from biped_drake.design import exact
    from biped_drake.design.exact import ExactStep

    st, x = step
    first = st.exact_step()

    def no_trace(*_):
        raise AssertionError("a pass was traced again though its program was stored")

    for name in ("_ssp_pass", "_dsp_passes", "_outputs_pass"):
        monkeypatch.setattr(ExactStep, name, no_trace)
    monkeypatch.setattr(exact, "_JITTED", {})  # as a new process: from the file, not this one's memo
    second = ExactStep(st, store=first.store)
    assert second.loaded, "the stored programs were not loaded"
    for a, b, what in zip(first(x), second(x), ("J", "g", "dJ/dx", "dg/dx")):
        assert np.array_equal(a, b), f"{what} differs between the traced and the loaded program"


def test_a_later_program_in_the_process_is_neither_loaded_nor_traced(step, monkeypatch):
    """A second ExactStep of the same setup in one process takes the first one's jitted passes:
    no file is read and nothing is traced, and the numbers are the same."""
    from biped_drake.design import exact
    from biped_drake.design.exact import ExactStep

    st, x = step
    first = st.exact_step()

    def refuse(*_):
        raise AssertionError("the programs were read or traced again in the same process")

    monkeypatch.setattr(exact, "load_programs", refuse)
    monkeypatch.setattr(ExactStep, "_exported", refuse)
    second = ExactStep(st, store=first.store)
    assert second.loaded and second._outputs is first._outputs, "the process's jitted passes were not reused"
    for a, b, what in zip(first(x), second(x), ("J", "g", "dJ/dx", "dg/dx")):
        assert np.array_equal(a, b), f"{what} differs between the two ExactSteps"


def test_program_key_follows_the_model_not_the_solver(config):
    """program_key changes with the step's durations and a model number (joint damping), not with
    how the optimizer drives it (gradients, screening, scaling)."""
    import dataclasses as dc

    from biped_drake.design.exact import program_key

    def key(cfg, durations=(0.5, 0.5, 0.5)):
        eng = Engine(cfg)
        return program_key(eng.shooting(eng.springs("linear"), durations, free_rest_angles=True))

    base = key(config)
    o = config.optimization
    solver_only = dc.replace(
        config,
        optimization=dc.replace(o, gradients="exact", row_screening="slack", variable_scaling="cost_curvature"),
    )
    assert key(solver_only) == base, "a solver setting changed the program's key"
    assert key(config, (1.0, 0.5, 0.5)) != base, "the SSP's duration did not change the program's key"
    damped = dc.replace(config, robot=dc.replace(config.robot, joint_damping_Nms_per_rad=0.1))
    assert key(damped) != base, "the joint damping did not change the program's key"


def test_a_corrupt_program_file_is_not_loaded(tmp_path):
    from biped_drake.design.exact import load_programs

    assert load_programs(tmp_path / "missing.npz") is None
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"PK\x03\x04 not a zip")
    assert load_programs(bad) is None
