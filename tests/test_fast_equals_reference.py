"""Fast implementation equals reference, in one harness (as crocoddyl's tests check each fast
model against its reference): the planar model against Drake's MultibodyPlant, the compiled swing
kernel against the numpy and traced step model, the exact (JAX) program against the numpy model
and its central differences, and the compiled drive against `drive_actuation` on floats.

Each case is a `Case`: a name, the fast implementation, the reference, the inputs both are
evaluated at, and a tolerance on |fast - reference| / scale (the scale a function of the
reference; 1 for an absolute tolerance). A failure names the case, the input and the worst index."""

from __future__ import annotations

import copy
import dataclasses as dc
import functools
from pathlib import Path
from typing import Callable

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
WARM = ROOT / "configs" / "warm_starts" / "paper_linear.yaml"


@dc.dataclass(frozen=True)
class Case:
    name: str
    fast: Callable  # input -> array
    reference: Callable  # input -> array of the same shape
    inputs: list
    tolerance: float
    scale: Callable = lambda ref: 1.0  # noqa: E731  (the error's scale from the reference; 1: absolute)
    label: Callable = lambda index: ""  # noqa: E731  (what an index of the arrays is)


def check(case: Case) -> float:
    """The worst error of `case` over its inputs; asserts it within the tolerance."""
    assert case.inputs, f"{case.name}: no inputs"
    worst = (-1.0, None, None, None, None)
    for n, x in enumerate(case.inputs):
        fast, ref = np.asarray(case.fast(x), float), np.asarray(case.reference(x), float)
        assert fast.shape == ref.shape, f"{case.name}, input {n}: shape {fast.shape} against {ref.shape}"
        err = np.atleast_1d(np.abs(fast - ref) / case.scale(ref))
        i = tuple(int(k) for k in np.unravel_index(int(np.argmax(err)), err.shape))
        if np.isnan(err[i]) or (not np.isnan(worst[0]) and err[i] > worst[0]):  # a NaN is the worst
            worst = (float(err[i]), n, i, np.atleast_1d(fast)[i], np.atleast_1d(ref)[i])
    err, n, i, f, r = worst
    index = i[0] if len(i) == 1 else i
    what = case.label(index)
    assert err <= case.tolerance, (
        f"{case.name}: input {n}, index {index}{' ' + what if what else ''}: fast {f!r} against reference {r!r},"
        f" error {err:.2e} above {case.tolerance:.0e}"
    )
    return err


# --- what the cases are built on (once per module) ------------------------------------------------
@functools.cache
def _config(swing_ankle: str = "powered"):
    from biped_drake.config import load_config

    config = load_config()
    if swing_ankle == "passive":  # configs/readings/passive_swing_ankle.yaml's reading
        config = copy.deepcopy(config)
        config.optimization.swing_ankle = "passive"
    return config


@functools.cache
def _models(swing_ankle: str = "powered"):
    from biped_drake.design.optimizer.step_models import StepModels

    return StepModels(_config(swing_ankle))


def _relative_to_row(ref):
    return 1.0 + np.abs(ref)


# --- the planar model against the MultibodyPlant ----------------------------------------------------
def _plant_states(count=25, seed=3):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-1, 1, 9), rng.uniform(-3, 3, 9), rng.uniform(-20, 20, 9)) for _ in range(count)]


def _plant_at(q, v):
    plant = _models().dyn.handles.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    plant.SetVelocities(context, v)
    return plant, context


def _plant_inverse_dynamics(x):
    from pydrake.multibody.tree import MultibodyForces

    q, v, a = x
    plant, context = _plant_at(q, v)
    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(context, forces)
    return plant.CalcInverseDynamics(context, a, forces)


def _plant_mass_matrix(q, v, a):
    plant, context = _plant_at(q, v)
    return plant.CalcMassMatrix(context)


def planar_inverse_dynamics():
    return Case(
        "planar inverse dynamics = plant's CalcInverseDynamics",
        lambda x: _models().planar.inverse_dynamics(*x),
        _plant_inverse_dynamics,
        _plant_states(),
        1e-9,
    )


def planar_mass_matrix():
    return Case(
        "planar mass matrix = plant's CalcMassMatrix",
        lambda x: _models().planar.mass_matrix(x[0]),
        lambda x: _plant_mass_matrix(*x),
        _plant_states(),
        1e-9,
    )


def planar_batched():
    """The batched evaluation of seven states equals each state's own."""
    rng = np.random.default_rng(4)
    Q, V, A = rng.uniform(-1, 1, (7, 9)), rng.uniform(-1, 1, (7, 9)), rng.uniform(-1, 1, (7, 9))
    return Case(
        "planar inverse dynamics batched = one state at a time",
        lambda x: _models().planar.inverse_dynamics(*x),
        lambda x: np.array([_models().planar.inverse_dynamics(x[0][i], x[1][i], x[2][i]) for i in range(7)]),
        [(Q, V, A)],
        1e-12,
        _relative_to_row,
    )


def planar_swing_rows():
    """The swing rows summed over the swing leg's bodies only equal the full M and h rows."""
    from biped_drake.design.batched.stepmodel import SWING_ROWS

    rng = np.random.default_rng(5)
    pb = _models().planar

    def full(x):
        M, h = pb.mass_matrix_and_bias(*x)
        return np.concatenate([M[:, SWING_ROWS].reshape(len(M), -1), h[:, SWING_ROWS]], axis=1)

    def rows(x):
        Mr, hr = pb.mass_matrix_rows_and_bias(*x, SWING_ROWS)
        return np.concatenate([Mr.reshape(len(Mr), -1), hr], axis=1)

    return Case(
        "planar M and h swing rows = the full M and h's rows",
        rows,
        full,
        [(rng.uniform(-1, 1, (20, 9)), rng.uniform(-3, 3, (20, 9)))],
        1e-12,
    )


# --- the swing kernel (numba) against the step model ------------------------------------------------
def _swing_setup(swing_ankle):
    from biped_drake.design.batched import swing_kernel
    from biped_drake.design.batched.stepmodel import (
        KIND_INDEX,
        SWING_ROWS,
        SWING_ROWS_PASSIVE_ANKLE,
        SpringArrays,
        swing_joints,
    )

    models = _models(swing_ankle)
    st = models.shooting(models.springs("composite"), (1.0, 0.5, 0.5))
    n = swing_joints(st.model)
    assert n == (3 if swing_ankle == "passive" else 2)
    tables = swing_kernel.SwingTables(models.planar, SWING_ROWS_PASSIVE_ANKLE if n == 3 else SWING_ROWS)
    sp = SpringArrays.from_spring_set(st.springs, 1)
    sp.k_prime[:] = [2.0, 3.0, 1.5]  # appended springs engaged on one side of each activation angle
    return st.model, n, tables, sp, swing_kernel.spring_rows(sp, *KIND_INDEX[3 : 3 + n])


def swing_derivative(swing_ankle):
    """The kernel's derivative (which the rollout steps) against stepmodel.swing_derivative at
    random states, with composite springs on both sides of their activation angle; the swing
    hip and knee (the foot level), or with a passive swing ankle the hip, knee and ankle."""
    from biped_drake.design.batched import swing_kernel
    from biped_drake.design.batched.stepmodel import swing_derivative as numpy_derivative

    model, n, tables, sp, spring = _swing_setup(swing_ankle)
    rng = np.random.default_rng(11)
    inputs = []
    for _ in range(30):
        qs, vs, as_ = rng.uniform(-0.6, 0.6, 6), rng.uniform(-2, 2, 6), rng.uniform(-10, 10, 6)
        inputs.append((qs, vs, as_, np.r_[rng.uniform(-0.8, 0.8, n), rng.uniform(-3, 3, n)]))
    return Case(
        f"swing kernel derivative = numpy swing_derivative, swing ankle {swing_ankle}",
        lambda x: swing_kernel.derivative(tables, *x, spring[0], model.b_off),
        lambda x: numpy_derivative(model, *(a[None] for a in x), sp)[0],
        inputs,
        1e-10,
        lambda ref: 1.0 + np.max(np.abs(ref)),
    )


def swing_rollout(swing_ankle):
    """The kernel's rollout (ssp_rollout on numpy arrays) against the same scheme traced in JAX
    (ssp_rollout on JAX arrays: a lax.scan of the trapezoid on swing_derivative's equations), the
    stance leg on a polynomial over an SSP grid of 60 steps."""
    import jax.numpy as jnp

    import biped_drake.design.batched.exact  # noqa: F401  (JAX in float64)
    from biped_drake.design.batched.stepmodel import poly_basis, poly_eval, ssp_rollout

    model, n, _, sp, _ = _swing_setup(swing_ankle)
    st = _models(swing_ankle).shooting(_models(swing_ankle).springs("composite"), (1.0, 0.5, 0.5))
    T = 0.6
    c = np.array([[0.3, -0.2, 0.1, 0.0], [0.2, 0.1, -0.1, 0.05], [-0.1, 0.0, 0.2, 0.1]])[None]
    zero = np.zeros((1, 3))
    grid = np.linspace(0, T, 61)
    motion = poly_eval(poly_basis(grid / T), st.q1[None, 3:6], zero, st.q3[None, 3:6], zero, c, T)
    x0 = np.r_[st.q1[6 : 6 + n], np.zeros(n)][None]

    def traced(x):
        return np.asarray(ssp_rollout(model, *(jnp.asarray(a) for a in x[:5]), x[5]))

    return Case(
        f"swing kernel rollout = the traced rollout, swing ankle {swing_ankle}",
        lambda x: ssp_rollout(model, *x),
        traced,
        [(*motion, x0, np.diff(grid), sp)],
        1e-10,
        _relative_to_row,
    )


# --- the exact (JAX) program against the numpy model ------------------------------------------------
@functools.cache
def _exact_step(which: str):
    """(step, x) of the linear step off the paper's warm start, the powered-swing step (baseline b)
    off its own, or the passive-swing-ankle step (a 6-state rollout) off the paper's."""
    from biped_drake.config import load_config
    from biped_drake.design.optimizer.step_models import StepModels
    from biped_drake.design.optimizer.warm_start import load_warm_start

    warm, config = WARM, _config()
    if which == "powered":
        config = load_config(ROOT / "configs" / "readings" / "powered_optimum.yaml")
        warm = ROOT / "configs" / "warm_starts" / "powered_optimum.yaml"
    elif which == "passive ankle":
        config = load_config(ROOT / "configs" / "readings" / "passive_swing_ankle.yaml")
    models = StepModels(config)
    ws = load_warm_start(warm)
    st = models.shooting(models.springs("linear"), ws["durations_s"], free_rest_angles=True)
    assert st.model.passive_swing_ankle == (which == "passive ankle")
    x = np.asarray(ws["parameters"], float)
    seeds = range(5, 50) if which == "powered" else (5,)
    for seed in seeds:  # off the optimum (no constraint on its bound), the powered one off |.|'s kinks
        xs = x + 0.01 * np.random.default_rng(seed).standard_normal(x.size)
        if which != "powered" or _nearest_kink(st, xs) > 1e-4:
            return st, xs
    raise AssertionError("no perturbation of the powered step clear of |.|'s kinks")


def _nearest_kink(st, x) -> float:
    """The least |value| (N*m, N) of what the constraints take |.| of: the torques, the feet's f_y and
    their CoP moments. With every motor on, the powered step's small DSP torques cross zero, and a
    central difference that straddles a kink of |tau| is not its derivative: measured at seed 5, a
    torque 2.3e-5 N*m from zero, central -2.28 at step 1e-5 against -4.67 exact and at 1e-6."""
    values = []
    for ph in st.phases(x[None]):
        values.append(ph.tau[..., ph.powered].ravel())
        for f in (ph.f_left,) if ph.name == "SSP" else (ph.f_left, ph.f_right):
            values += [f[..., 1].ravel(), (f[..., 0] - st.model.ankle_z * f[..., 1]).ravel()]
    return float(np.min(np.abs(np.concatenate(values))))


def exact_values(which):
    """J (summed over its phases) and every constraint from the JAX trace (its swing rollout a
    lax.scan, the numpy path's the numba kernel) against the numpy model: J within 1e-11 of
    itself, each constraint within 1e-11 of 1 + |its value|."""
    st, x = _exact_step(which)
    names = st.outputs(x[None])[4]

    def fast(x):
        J_phases, g, _, _ = st.exact_step()(x)
        return np.r_[J_phases.sum(), g]

    def reference(x):
        J, G, *_ = st.outputs(x[None])
        return np.r_[J[0], G[0]]

    return Case(
        f"exact values = the numpy model, {which} step",
        fast,
        reference,
        [x],
        1e-11,
        lambda ref: np.r_[ref[0], 1.0 + np.abs(ref[1:])],
        lambda i: "J" if i == 0 else f"constraint '{names[i - 1]}' (row {i - 1})",
    )


def exact_jacobian(which):
    """dJ/dx and dg/dx against central differences of the numpy model, within 1e-7 of each row's
    scale (1 + the row's largest central difference): at step 1e-5 measured 9e-9 (1e-4: 9e-7,
    the h^2 of the truncation error), a wrong chain rule being off by O(1); the powered step at
    1e-6, which with every |.| argument 1e-4 or more from zero straddles no kink below a slope of 100."""
    st, x = _exact_step(which)
    names = st.outputs(x[None])[4]
    h = 1e-6 if which == "powered" else 1e-5

    def fast(x):
        _, _, dJ, dG = st.exact_step()(x)
        return np.vstack([dJ.sum(axis=0), dG])

    def central(x):
        n = x.size
        J, G, *_ = st.outputs(np.vstack([x + h * np.eye(n), x - h * np.eye(n)]))
        return np.vstack([(J[:n] - J[n:]) / (2 * h), ((G[:n] - G[n:]) / (2 * h)).T])

    def label(index):
        i, k = index
        return f"dJ/dx[{k}]" if i == 0 else f"d '{names[i - 1]}' (row {i - 1}) / dx[{k}]"

    return Case(
        f"exact Jacobian = central differences ({h:.0e}) of the numpy model, {which} step",
        fast,
        central,
        [x],
        1e-7,
        lambda ref: 1.0 + np.max(np.abs(ref), axis=1, keepdims=True),
        label,
    )


# --- the compiled drive against the rule on floats ---------------------------------------------------
def drive_inputs(motor, n, seed=3, trials=200):
    """(command, gain, rate) of 200 trials over commands, gains (30 % off) and rates to 1.5 times
    the no-load rate, which reach the torque limit and the supply cut in both directions."""
    rng = np.random.default_rng(seed)
    w0 = motor.supply_voltage_V / (motor.torque_constant_Nm_per_A * motor.gear_ratio)  # no-load rate
    out = []
    for _ in range(trials):
        command = rng.uniform(-3.0, 3.0, n)
        gain = np.where(rng.random(n) < 0.3, 0.0, rng.uniform(0.0, 1.0, n))
        out.append((command, gain, rng.uniform(-1.5 * w0, 1.5 * w0, n)))
    return out


def compiled_drive(off_state):
    """The plant's actuation (the drive rule compiled into a C++ SymbolicVectorSystem) and the
    meter's cut flags equal the rule on floats (`drive_actuation`, which the meter and the logs
    use), the torque limit 2 N*m, above the 1.5 N*m stall torque, so the supply cuts too."""
    from biped_drake.model.motor import QUANTITIES, MotorDrive, drive_actuation

    m = dc.replace(_config().motor, off_state=off_state)
    n = 6
    limit = np.full(n, 2.0)
    drive = MotorDrive(m, v_index=np.arange(n), num_positions=n, num_velocities=n, effort_limits=limit)
    context = drive.CreateDefaultContext()

    def fast(x):
        command, gain, w = x
        drive.GetInputPort("torque_command").FixValue(context, command)
        drive.GetInputPort("enable").FixValue(context, gain)
        drive.GetInputPort("plant_state").FixValue(context, np.concatenate([np.zeros(n), w]))
        saturated = drive.GetOutputPort("log").Eval(context)[QUANTITIES.index("saturated") * n :][:n]
        return np.r_[drive.GetOutputPort("actuation").Eval(context), saturated]

    def reference(x):
        expected, cut = drive_actuation(*x, m, limit)
        return np.r_[expected, cut.astype(float)]

    return Case(
        f"compiled drive actuation = drive_actuation on floats, off state {off_state}",
        fast,
        reference,
        drive_inputs(m, n),
        1e-12,
        lambda ref: 1.0 + np.abs(ref),  # np.allclose's atol 1e-12 + rtol 1e-12
        lambda i: f"joint {i} actuation" if i < n else f"joint {i - n} cut flag",
    )


LINES_SETUPS = [("open", False), ("short", False), ("open", True), ("short", True)]


@functools.cache
def _lines_drive(off_state: str, compensated: bool):
    """(motor, gain rows, torque limit, drive, its context, inputs) of the lines rule: the gains a
    held trajectory of rows in [0, 1] (off, below and above the gear's efficiency, on), the torque
    limit at most the stall torque; 2000 trials (row, time inside its step, command beyond L / g at
    the small gains, rates that reach the torque limit and the supply's cut on the drive line and
    on the back-driven one)."""
    from biped_drake.model.motor import MotorDrive
    from biped_drake.sim.schedule import held_at_steps

    m = dc.replace(_config().motor, off_state=off_state, back_emf_compensated=compensated)
    rng = np.random.default_rng(5)
    n, h = 6, 1e-3
    rows = rng.choice([0.0, 0.05, 0.3, 0.5, 0.8, 1.0], size=(300, n))
    limit = np.full(n, 1.47)
    drive = MotorDrive(
        m, v_index=np.arange(n), num_positions=n, num_velocities=n, effort_limits=limit, enable=held_at_steps(rows, h)
    )
    w0 = m.supply_voltage_V / (m.torque_constant_Nm_per_A * m.gear_ratio)  # no-load rate
    inputs = []
    for _ in range(2000):
        j = int(rng.integers(0, len(rows)))
        t = j * h + rng.uniform(-0.45, 0.45) * h
        command = rng.uniform(-10.0, 10.0, n)
        w = rng.choice([rng.uniform(-3 * w0, 3 * w0), rng.uniform(-w0, w0), rng.uniform(-w0, w0), 0.0], size=n)
        inputs.append((j, t, command, w))
    return m, rows, limit, drive, drive.CreateDefaultContext(), inputs


def compiled_lines_drive(off_state, compensated):
    """The drive of a held gain trajectory (the lines rule compiled, the gains played inside)
    against `drive_actuation` at the trajectory's gains; its `enable` output the trajectory."""
    from biped_drake.model.motor import drive_actuation

    m, rows, limit, drive, context, inputs = _lines_drive(off_state, compensated)
    n = rows.shape[1]

    def fast(x):
        j, t, command, w = x
        context.SetTime(t)
        drive.GetInputPort("torque_command").FixValue(context, command)
        drive.GetInputPort("plant_state").FixValue(context, np.concatenate([np.zeros(n), w]))
        return np.r_[drive.GetOutputPort("actuation").Eval(context), drive.GetOutputPort("enable").Eval(context)]

    def reference(x):
        j, _, command, w = x
        return np.r_[drive_actuation(command, rows[j], w, m, limit)[0], rows[j]]

    return Case(
        f"compiled lines drive = drive_actuation on floats, off state {off_state}, compensated {compensated}",
        fast,
        reference,
        inputs,
        1e-12,
        lambda ref: 1.0 + np.abs(ref),
        lambda i: f"joint {i} actuation" if i < n else f"joint {i - n} enable output",
    )


def lines_on_floats(off_state, compensated):
    """`lines_actuation` on floats (the rule the lines drive compiles) against `drive_actuation`."""
    from biped_drake.model.motor import drive_actuation, lines_actuation

    m, rows, limit, _, _, inputs = _lines_drive(off_state, compensated)
    return Case(
        f"lines_actuation = drive_actuation on floats, off state {off_state}, compensated {compensated}",
        lambda x: lines_actuation(x[2], rows[x[0]], x[3], m, limit),
        lambda x: drive_actuation(x[2], rows[x[0]], x[3], m, limit)[0],
        inputs,
        1e-12,
        lambda ref: 1.0 + np.abs(ref),
    )


CASES = {
    "planar_inverse_dynamics": planar_inverse_dynamics,
    "planar_mass_matrix": planar_mass_matrix,
    "planar_batched": planar_batched,
    "planar_swing_rows": planar_swing_rows,
    "swing_derivative_powered_ankle": functools.partial(swing_derivative, "powered"),
    "swing_derivative_passive_ankle": functools.partial(swing_derivative, "passive"),
    "swing_rollout_powered_ankle": functools.partial(swing_rollout, "powered"),
    "swing_rollout_passive_ankle": functools.partial(swing_rollout, "passive"),
    "exact_values_linear": functools.partial(exact_values, "linear"),
    "exact_values_powered": functools.partial(exact_values, "powered"),
    "exact_values_passive_ankle": functools.partial(exact_values, "passive ankle"),
    "exact_jacobian_linear": functools.partial(exact_jacobian, "linear"),
    "exact_jacobian_powered": functools.partial(exact_jacobian, "powered"),
    "exact_jacobian_passive_ankle": functools.partial(exact_jacobian, "passive ankle"),
    "compiled_drive_open": functools.partial(compiled_drive, "open"),
    "compiled_drive_short": functools.partial(compiled_drive, "short"),
    **{
        f"{kind}_{off}{'_compensated' if comp else ''}": functools.partial(factory, off, comp)
        for kind, factory in (("compiled_lines_drive", compiled_lines_drive), ("lines_on_floats", lines_on_floats))
        for off, comp in LINES_SETUPS
    },
}


@pytest.mark.parametrize("name", list(CASES))
def test_fast_equals_reference(name):
    check(CASES[name]())


def test_the_lines_drive_plays_its_gains_exactly():
    """The lines drive's `enable` output is the held gain trajectory itself, to the bit, at every
    trial time (the actuation case above checks it beside the torques to 1e-12)."""
    _, rows, _, drive, context, inputs = _lines_drive("open", False)
    for j, t, _, _ in inputs:
        context.SetTime(t)
        played = drive.GetOutputPort("enable").Eval(context)
        assert np.array_equal(played, rows[j]), f"t = {t:.6f} s (step {j}): enable {played} against {rows[j]}"


def test_the_drive_inputs_reach_the_supply_cut():
    """The compiled-drive cases' trials exercise the cut (else they test the unsaturated line only)."""
    from biped_drake.model.motor import drive_actuation

    m = _config().motor
    cuts = sum(int(drive_actuation(*x, m, np.full(6, 2.0))[1].sum()) for x in drive_inputs(m, 6))
    assert cuts > 10, f"only {cuts} supply cuts: the trials do not exercise the cut"


@pytest.mark.parametrize("off_state, compensated", LINES_SETUPS)
def test_the_lines_drive_compiles_the_lines_rule_and_its_inputs_reach_the_cut(monkeypatch, off_state, compensated):
    """The lines cases' drive compiles `lines_actuation` (not the drive's own rule) with the gains
    played inside (no `enable` input), and their trials reach the supply's cut on the back-driven
    line and on the drive line (except for an uncompensated drive's winding shorted, which damps
    at b_e whatever the gain: its drive line never cuts)."""
    import biped_drake.model.motor as motor_module
    from biped_drake.model.motor import MotorDrive, drive_actuation, lines_actuation
    from biped_drake.sim.schedule import held_at_steps

    m, rows, limit, _, _, inputs = _lines_drive(off_state, compensated)
    compiled_lines = []
    monkeypatch.setattr(
        motor_module, "lines_actuation", lambda *a, **k: compiled_lines.append(1) or lines_actuation(*a, **k)
    )
    n = rows.shape[1]
    drive = MotorDrive(
        m,
        v_index=np.arange(n),
        num_positions=n,
        num_velocities=n,
        effort_limits=limit,
        enable=held_at_steps(rows, 1e-3),
    )
    assert compiled_lines and not drive.HasInputPort("enable"), "the lines rule, the gains played inside"
    w0 = m.supply_voltage_V / (m.torque_constant_Nm_per_A * m.gear_ratio)
    cuts = {"drive": 0, "back": 0}
    for j, _, command, w in inputs:
        expected, cut = drive_actuation(command, rows[j], w, m, limit)
        driving = cut & (np.abs(w) <= w0) & (expected * w >= 0)
        cuts["drive"] += int(driving.sum())
        cuts["back"] += int((cut & ~driving).sum())
    shorted = off_state == "short" and not compensated
    assert cuts["back"] > 10 and (cuts["drive"] > 10 or shorted), f"supply cuts {cuts}"


def test_the_harness_fails_on_a_difference():
    """check() fails on a fast implementation off by more than the tolerance, naming the case and
    the worst index, and on a NaN."""
    ok = Case("identity", lambda x: x, lambda x: x, [np.arange(3.0)], 0.0)
    assert check(ok) == 0.0
    off = dc.replace(ok, name="off at index 2", fast=lambda x: x + np.array([0.0, 1e-9, 1e-6]), tolerance=1e-8)
    with pytest.raises(AssertionError, match="off at index 2: input 0, index 2: fast"):
        check(off)
    with pytest.raises(AssertionError, match="nan"):
        check(dc.replace(ok, name="nan", fast=lambda x: np.where(x == 1, np.nan, x)))
