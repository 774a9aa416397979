"""Exact gradients (design.batched.exact): the program's phases and columns, its stored and shared
programs and their keys. Its values against the batched numpy model and its forward-mode Jacobian
against central differences: tests/test_fast_equals_reference.py."""

import numpy as np
import pytest

from biped_drake.choices import STEP_PHASES
from biped_drake.design.optimizer.step_models import StepModels
from biped_drake.design.optimizer.warm_start import load_warm_start

WARM = "configs/warm_starts/paper_linear.yaml"


@pytest.fixture(scope="module")
def step(config):
    from pathlib import Path

    models = StepModels(config)
    ws = load_warm_start(Path(__file__).resolve().parent.parent / WARM)
    st = models.shooting(models.springs("linear"), ws["durations_s"], free_rest_angles=True)
    rng = np.random.default_rng(5)
    x = np.asarray(ws["parameters"], float)
    return st, x + 0.01 * rng.standard_normal(x.size)  # off the optimum: no constraint sits on its bound


def test_cost_per_phase_is_named(step):
    """The exact program's J comes per phase, in the order the optimizer's cost_phases names."""
    st, x = step
    J_phases, _, _, _ = st.exact_step()(x)
    phases = st.phases(x[None])
    for name, value, ph in zip(STEP_PHASES, J_phases, phases):
        e = st.cost_rate(ph)[0]
        ref = float(np.sum(0.5 * (e[1:] + e[:-1]) * np.diff(ph.time)))
        assert ph.name == name and abs(value - ref) <= 1e-9 * (1 + ref), f"{name}: exact {value} against {ref}"


def test_each_phase_depends_only_on_its_columns(step):
    """The exact program carries each phase's tangents along `phase_columns` only, and the batched
    model computes a phase once per distinct row of them: a column outside a phase's set must leave
    that phase's arrays unchanged. Each perturbed point is its own batch of one (no row sharing);
    DSP2 starts from DSP1's end, which the t4 state fixes (the bumps vanish at s = 1)."""
    from biped_drake.design.batched.exact import FIELDS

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
    from biped_drake.design.batched import exact
    from biped_drake.design.batched.exact import ExactStep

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
    from biped_drake.design.batched import exact
    from biped_drake.design.batched.exact import ExactStep

    st, x = step
    first = st.exact_step()

    def refuse(*_):
        raise AssertionError("the programs were read or traced again in the same process")

    monkeypatch.setattr(exact, "load_programs", refuse)
    monkeypatch.setattr(ExactStep, "_jitted", refuse)
    second = ExactStep(st, store=first.store)
    assert second.loaded and second._outputs is first._outputs, "the process's jitted passes were not reused"
    for a, b, what in zip(first(x), second(x), ("J", "g", "dJ/dx", "dg/dx")):
        assert np.array_equal(a, b), f"{what} differs between the two ExactSteps"


def test_program_key_follows_the_structure_not_the_numbers(config):
    """program_key changes with the step's structure (its SSP's duration bucket, the spring mode),
    not with a model number (joint damping, the durations within a bucket: inputs of the programs)
    nor with how the optimizer drives it (gradients, screening, scaling)."""
    import dataclasses as dc

    from biped_drake.design.batched.exact import program_key

    def key(cfg, durations=(0.5, 0.5, 0.5), mode="linear"):
        models = StepModels(cfg)
        return program_key(models.shooting(models.springs(mode), durations, free_rest_angles=True))

    base = key(config)
    o = config.optimization
    solver_only = dc.replace(
        config,
        optimization=dc.replace(o, gradients="exact", row_screening="slack", variable_scaling="cost_curvature"),
    )
    assert key(solver_only) == base, "a solver setting changed the program's key"
    assert key(config, (1.0, 0.5, 0.5)) != base, "an SSP of another bucket did not change the program's key"
    assert key(config, (0.3, 0.2, 0.6)) == base, "a timing of the same SSP bucket (numbers) changed the program's key"
    assert key(config, mode="composite") != base, "the spring mode did not change the program's key"
    damped = dc.replace(config, robot=dc.replace(config.robot, joint_damping_Nms_per_rad=0.1))
    assert key(damped) == base, "the joint damping (a number, an input of the programs) changed the key"


def _exact_equals_numpy(st, x, programs: set, what: str):
    """The exact program's J and rows at x equal the numpy model's (1e-11, relative); the program's
    identity added to `programs`; its rows returned."""
    J, G, _, _, names = st.outputs(x[None])
    program = st.exact_step()
    J_phases, g, _, _ = program(x)
    programs.add(id(program._outputs))
    assert abs(J_phases.sum() - J[0]) <= 1e-11 * J[0], f"{what}: J exact {J_phases.sum()} against numpy {J[0]}"
    err = np.abs(g - G[0]) / (1.0 + np.abs(G[0]))
    i = int(np.argmax(err))
    assert err[i] < 1e-11, f"{what}: '{names[i]}' (row {i}) exact {g[i]} against numpy {G[0, i]}"
    return g


def test_models_of_one_structure_share_one_program(config, step):
    """Eight models of the step's structure (joint damping x two spring stiffnesses x the
    groups' masses and inertias scaled through `with_numbers`) trace at most once in all and
    share one jitted program, each with its own numbers: J and every constraint equal the numpy
    model's with the same numbers within 1e-11 of each row's scale. The damped and the heavier
    models' constraints differ from the base's, so numbers the programs ignored would fail."""
    import dataclasses as dc

    from biped_drake.config import PITCH_JOINTS
    from biped_drake.design.batched import exact

    base_st, x = step
    traces = exact.traces
    programs, base_g = set(), None
    for damping in (config.robot.joint_damping_Nms_per_rad, 0.1):
        cfg = dc.replace(config, robot=dc.replace(config.robot, joint_damping_Nms_per_rad=damping))
        models = StepModels(cfg)
        for k in (None, 2.0):
            springs = models.springs("linear", None if k is None else dict.fromkeys(PITCH_JOINTS, k))
            st0 = models.shooting(springs, base_st.durations, free_rest_angles=True)
            xk = x.copy()
            xk[st0.layout.k] = st0.initial_parameters()[st0.layout.k]
            n = st0.numbers()
            for scale in (1.0, 1.1):
                st = st0.with_numbers(
                    {"planar.mass": scale * n["planar.mass"], "planar.inertia": scale * n["planar.inertia"]}
                )
                what = f"damping {damping}, K {k}, masses x {scale}"
                g = _exact_equals_numpy(st, xk, programs, what)
                if base_g is None:
                    base_g = g
                elif k is None and (damping != config.robot.joint_damping_Nms_per_rad or scale != 1.0):
                    assert np.max(np.abs(g - base_g)) > 1e-6, f"{what}: the constraints equal the base model's"
    assert exact.traces - traces <= 1, f"{exact.traces - traces} traces for eight models of one structure"
    assert len(programs) == 1, f"{len(programs)} jitted programs for eight models of one structure"


def test_a_corrupt_program_file_is_not_loaded(tmp_path):
    from biped_drake.design.batched.exact import load_programs

    assert load_programs(tmp_path / "missing.npz") is None
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"PK\x03\x04 not a zip")
    assert load_programs(bad) is None


def test_an_altered_partial_or_foreign_program_file_is_not_loaded(step, tmp_path):
    """A stored file loads only whole, unaltered (its digest) and under its own key."""
    from biped_drake.design.batched.exact import load_programs, program_key

    st, _ = step
    path = st.exact_step().store / f"{program_key(st)}.npz"
    assert load_programs(path, path.stem) is not None, "the stored programs do not load"
    assert load_programs(path, "another step's key") is None, "a file of another key was loaded"
    with np.load(path) as f:
        arrays = dict(f)
    arrays["outputs"] = arrays["outputs"].copy()
    arrays["outputs"][arrays["outputs"].size // 2] ^= 1
    np.savez(tmp_path / "altered.npz", **arrays)
    assert load_programs(tmp_path / "altered.npz") is None, "a file with one bit changed was loaded"
    (tmp_path / "partial.npz").write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    assert load_programs(tmp_path / "partial.npz") is None, "half a file was loaded"


def test_a_second_process_waits_for_the_first_ones_trace(step, tmp_path, monkeypatch):
    """While another holds the store's lock (tracing), ExactStep finds no program, waits for the
    lock, then loads what the other stored instead of tracing it again."""
    import shutil
    import threading
    import time

    from biped_drake.design.batched import exact
    from biped_drake.design.batched.exact import ExactStep, file_lock, program_key

    st, x = step
    first = st.exact_step()
    name = f"{program_key(st)}.npz"
    tried, calls, load = threading.Event(), [], exact.load_programs

    def counted(*args):
        calls.append(args)
        tried.set()
        return load(*args)

    def no_trace(*_):
        raise AssertionError("traced though another process was storing the programs")

    monkeypatch.setattr(exact, "load_programs", counted)
    monkeypatch.setattr(ExactStep, "_traced", no_trace)
    monkeypatch.setattr(exact, "_JITTED", {})
    holding = threading.Event()

    def other():
        with file_lock((tmp_path / name).with_suffix(".lock")):
            holding.set()
            tried.wait(60)
            time.sleep(0.2)
            shutil.copy(first.store / name, tmp_path / name)

    thread = threading.Thread(target=other)
    thread.start()
    holding.wait(60)
    second = ExactStep(st, store=tmp_path)
    thread.join()
    assert second.loaded and len(calls) == 2, f"loaded {second.loaded} after {len(calls)} reads"
    for a, b, what in zip(first(x), second(x), ("J", "g", "dJ/dx", "dg/dx")):
        assert np.array_equal(a, b), f"{what} differs between the traced and the waited-for program"


def test_baseline_b_prime_cost_is_a_number_of_the_same_program(step, config):
    """`cost: powered_torque_squared` (baseline b') and the default torque cost are one program
    (the same `program_key`), told apart by the number `powered_cost_weight`: the exact J of
    each equals its numpy J within 1e-11, and the two J differ (so the weight reaches the program)."""
    import dataclasses as dc
    from pathlib import Path

    from biped_drake.design.batched.exact import program_key

    st, x = step
    powered_config = dc.replace(config, optimization=dc.replace(config.optimization, cost="powered_torque_squared"))
    models = StepModels(powered_config)
    ws = load_warm_start(Path(__file__).resolve().parent.parent / WARM)
    st_b = models.shooting(models.springs("linear"), ws["durations_s"], free_rest_angles=True)
    assert program_key(st_b) == program_key(st), "baseline b''s cost compiles a program of its own"
    for label, s in (("torque_squared", st), ("powered_torque_squared", st_b)):
        J_phases, _, _, _ = s.exact_step()(x)
        J = s.outputs(x[None])[0][0]
        assert abs(J_phases.sum() - J) <= 1e-11 * J, f"{label}: exact J {J_phases.sum()} against numpy {J}"
    J_own, J_b = st.outputs(x[None])[0][0], st_b.outputs(x[None])[0][0]
    assert abs(J_b - J_own) > 1e-3 * J_own, f"the two costs agree ({J_own} and {J_b}): the weight is not read"


def test_the_ssp_knots_are_fixed_fractions_of_its_bucket(config):
    """The SSP's knots (`steplayout.ssp_fractions`): an SSP of a bucket's own duration D = 0.5 s x
    2^k has exactly `ssp_grid(D, h)`'s instants (the paper's 0.5 s step keeps its grid); every SSP
    in (D/2, D] has the same knot count, the same fractions, and no step longer than h; an SSP
    just past D takes the next bucket's."""
    from biped_drake.design.optimizer.steplayout import ssp_bucket, ssp_fractions, ssp_grid

    h = config.optimization.integration_step_s
    for D in (0.25, 0.5, 1.0, 2.0):
        assert ssp_bucket(D) == D, f"an SSP of {D} s is not its own bucket"
        assert ssp_bucket(D * (1 + 1e-9)) == 2 * D, f"an SSP just past {D} s stays in its bucket"
        assert ssp_bucket(D / 2 * (1 + 1e-9)) == D, f"an SSP just past {D / 2} s is not in bucket {D}"
        assert np.array_equal(ssp_fractions(D, h) * D, ssp_grid(D, h)), f"SSP {D} s: not ssp_grid's instants"
        for T in np.linspace(D / 2 * (1 + 1e-6), D, 7):
            f = ssp_fractions(T, h)
            assert np.array_equal(f, ssp_fractions(D, h)), f"SSP {T:.4f} s: other fractions than its bucket's"
            steps = np.diff(f * T)
            assert np.all(steps > 0) and steps.max() <= h * (1 + 1e-12), f"SSP {T:.4f} s: a step of {steps.max()} s"
    models = StepModels(config)
    st = models.shooting(models.springs("linear"), (0.5, 0.5, 0.5), free_rest_angles=True)
    assert np.array_equal(st.t_ssp, ssp_grid(0.5, h)), "the paper's 0.5 s SSP does not keep ssp_grid's instants"


# t3 - t1, t4 - t3, t5 - t4 (s): SSPs over (0.25, 0.5], one bucket, and DSP shares from 0.2 to 0.6 s
TIMINGS = [(0.5, 0.5, 0.5), (0.45, 0.3, 0.6), (0.4, 0.4, 0.4), (0.35, 0.6, 0.25), (0.3, 0.2, 0.5), (0.3, 0.45, 0.3)]


def test_a_timing_sweep_compiles_once(step):
    """Six timings of the step's structure (SSP 0.3 to 0.5 s, DSPs 0.2 to 0.6 s: `TIMINGS`) trace at
    most once in all and share one jitted program, their durations an input (`numbers()`): J and
    every constraint equal the numpy model's at the same timing within 1e-11 of each row's scale,
    and each timing's constraints differ from the others' (a program that ignored the durations
    would fail)."""
    from biped_drake.design.batched import exact

    base_st, x = step
    models = StepModels(base_st.config)
    springs = models.springs("linear")
    traces, programs, seen = exact.traces, set(), []
    for durations in TIMINGS:
        st = models.shooting(springs, durations, free_rest_angles=True)
        what = f"durations {durations} s"
        g = _exact_equals_numpy(st, x, programs, what)
        for other, g_other in seen:
            assert np.max(np.abs(g - g_other)) > 1e-6, f"{what}: the constraints equal those at {other} s"
        seen.append((durations, g))
    assert exact.traces - traces <= 1, f"{exact.traces - traces} traces for a sweep of six timings"
    assert len(programs) == 1, f"{len(programs)} jitted programs for six timings of one SSP bucket"


def test_the_jacobian_at_another_timing_is_the_numpy_models(step):
    """At a timing off the paper's (SSP 0.35 s, DSPs 0.6 and 0.25 s: its grid the 0.5 s one's
    scaled by 0.7), dJ/dx and dg/dx of the program equal central differences (step 1e-5) of the
    numpy model within 1e-7 of each row's scale (1 + the row's largest central difference), as at
    the paper's timing (tests/test_fast_equals_reference.py)."""
    base_st, x = step
    models = StepModels(base_st.config)
    st = models.shooting(models.springs("linear"), (0.35, 0.6, 0.25), free_rest_angles=True)
    names = st.outputs(x[None])[4]
    _, _, dJ, dG = st.exact_step()(x)
    fast = np.vstack([dJ.sum(axis=0), dG])
    n, h = x.size, 1e-5
    J, G, *_ = st.outputs(np.vstack([x + h * np.eye(n), x - h * np.eye(n)]))
    central = np.vstack([(J[:n] - J[n:]) / (2 * h), ((G[:n] - G[n:]) / (2 * h)).T])
    err = np.abs(fast - central) / (1.0 + np.max(np.abs(central), axis=1, keepdims=True))
    i, k = np.unravel_index(int(np.argmax(err)), err.shape)
    row = "J" if i == 0 else f"'{names[i - 1]}' (row {i - 1})"
    assert err[i, k] <= 1e-7, f"d {row} / dx[{k}]: exact {fast[i, k]} against central {central[i, k]}, {err[i, k]:.1e}"
