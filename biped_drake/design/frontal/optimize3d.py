"""The frontal design solved (`design_frontal`): the 3D step of `step3d.FrontalStep` as one
nonlinear program, exact gradients, SNOPT or Ipopt, then the 3D gait of its answer with both
modes' torques from the 3D plant and the 3D evaluator's verdicts."""

from __future__ import annotations

import dataclasses as dc
import math
import time

import numpy as np

from biped_drake.config import BipedConfig
from biped_drake.design.frontal import rigid
from biped_drake.design.frontal.step3d import FRONTAL_KINDS, PHASE_NAMES, FrontalStep
from biped_drake.design.frontal.wrench import FrontalError
from biped_drake.gait import Gait


class FrontalStartError(ValueError):
    """A start that does not fit the design's parameter layout."""


class FrontalDesignError(FrontalError):
    """The frontal program has no feasible answer: the solver's verdict and the worst row; the
    solver's last point as `design`."""

    def __init__(self, message: str, design=None):
        super().__init__(message)
        self.design = design


class FrontalProgram:
    """A FrontalStep compiled: one program per phase, which returns its cost and rows and their
    derivatives in the columns it depends on (`FrontalStep.phase_columns`), forward mode."""

    def __init__(self, fs: FrontalStep):
        import jax
        import jax.numpy as jnp

        self.fs = fs
        self.columns = fs.phase_columns()
        self.bounds = {}

        def program(name):
            c = self.columns[name]

            def value(x):
                J, g, lo, hi = fs.phase_rows(x, name)
                self.bounds[name] = (lo, hi)  # numpy, fixed when traced
                y = jnp.concatenate([J[None], g])
                return y, y

            return jax.jit(lambda x: jax.jacfwd(lambda xs: value(x.at[c].set(xs)), has_aux=True)(x[c]))

        self._program = {name: program(name) for name in PHASE_NAMES}
        self.evaluations = 0
        self.on_evaluation = None  # called with the SSP's J after each evaluation (a progress bar)
        self._last = {}

    def compile(self, x):
        """Trace and compile every phase's program at x, the phases at once on threads (XLA
        compiles outside Python's lock); their bounds known from here on."""
        from concurrent.futures import ThreadPoolExecutor

        import jax.numpy as jnp

        xj = jnp.asarray(x, float)
        with ThreadPoolExecutor(len(PHASE_NAMES)) as pool:
            compiled = pool.map(lambda name: self._program[name].lower(xj).compile(), PHASE_NAMES)
            self._program = dict(zip(PHASE_NAMES, compiled))

    def phase(self, name, xs, base):
        """(y, dy/dxs) of phase `name`: y = [J, g...] at the full x `base` with its columns
        replaced by xs, the derivatives in those columns; cached at the last xs."""
        import jax.numpy as jnp

        key = (name, xs.tobytes())
        if self._last.get(name, (None,))[0] != key:
            x = np.array(base, float)
            x[self.columns[name]] = xs
            jac, y = self._program[name](jnp.asarray(x))
            self._last[name] = (key, np.asarray(y), np.asarray(jac))
            if name == PHASE_NAMES[0]:
                self.evaluations += 1
                if self.on_evaluation is not None:
                    self.on_evaluation(float(y[0]))
        return self._last[name][1], self._last[name][2]

    def _phases(self, x):
        import jax.numpy as jnp

        xj = jnp.asarray(x, float)
        return {name: tuple(map(np.asarray, self._program[name](xj))) for name in PHASE_NAMES}

    def values(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(J per phase (3,), g (m,)) at x."""
        parts = self._phases(x)
        return np.array([parts[n][1][0] for n in PHASE_NAMES]), np.concatenate([parts[n][1][1:] for n in PHASE_NAMES])

    def lower_upper(self) -> tuple[np.ndarray, np.ndarray]:
        return (
            np.concatenate([self.bounds[n][0] for n in PHASE_NAMES]),
            np.concatenate([self.bounds[n][1] for n in PHASE_NAMES]),
        )


def parameter_bounds(fs: FrontalStep) -> tuple[np.ndarray, np.ndarray]:
    """Box bounds of x: the postures' rolls and the t4 state inside the joints' limits, the rates
    within +-5 rad/s, the bumps and corrections within +-3 and +-1 rad (the stance leg's +-0.3 rad), the frontal springs within
    `springs.stiffness_bounds_Nm_per_rad` (the yaw spring no softer than the frontal grid's least:
    a passive yaw on no spring is held by nothing in the air) and their rest angles inside both
    legs' limits."""
    L = fs.layout
    lo, hi = np.full(L.size, -np.inf), np.full(L.size, np.inf)
    names = list(fs.names)
    lim = {k: (fs.q_lo[names.index(f"left_{k}")], fs.q_hi[names.index(f"left_{k}")]) for k in FRONTAL_KINDS}
    if L.free_postures:
        for i, kind in enumerate(("ankle_roll", "hip_roll", "ankle_roll", "hip_roll")):
            lo[L.postures.start + i], hi[L.postures.start + i] = lim[kind]
    for block, width in ((L.ssp, 3.0), (L.dsp1, 3.0), (L.dsp2, 3.0), (L.swing, 1.0), (L.stance, 0.3)):
        lo[block], hi[block] = -width, width
    t4 = np.arange(L.size)[L.t4]
    for i, kind in enumerate(("ankle_roll", "hip_roll")):
        lo[t4[i]], hi[t4[i]] = lim[kind]
        lo[t4[2 + i]], hi[t4[2 + i]] = -5.0, 5.0
    k_lo, k_hi = fs.config.springs.stiffness_bounds_Nm_per_rad
    yaw_lo = max(k_lo, min(fs.config.springs.frontal_stiffness_grid_Nm_per_rad))
    springs = np.arange(L.size)[L.springs]
    for i, kind in enumerate(FRONTAL_KINDS):
        lo[springs[2 * i]], hi[springs[2 * i]] = (yaw_lo if kind == "hip_yaw" else k_lo), k_hi
        a, b = lim[kind]  # symmetric limits: the mirrored rest stays inside the right leg's
        lo[springs[2 * i + 1]], hi[springs[2 * i + 1]] = max(a, -b), min(b, -a)
    return lo, hi


@dc.dataclass(frozen=True)
class FrontalDesign:
    """A solved frontal design: its parameters, J per phase, the solver's verdict and wall time."""

    x: np.ndarray
    J_phases: dict
    solver: str
    solver_result: str
    violation: float  # the worst row's shortfall (N, N*m, rad, m)
    worst: str
    evaluations: int
    wall_s: float
    compile_s: float

    @property
    def J(self) -> float:
        return float(sum(self.J_phases.values()))


# a warm start: Ipopt's barrier starts small and leaves the start where it is
IPOPT_WARM_START = {"warm_start_init_point": "yes", "mu_init": 1e-6, "bound_push": 1e-9, "bound_frac": 1e-9}
COST_UNITS = {"torque_squared": "N^2*m^2*s", "electrical": "J"}
# (config hash, Gait fingerprint) -> its FrontalProgram, compiled in this process: a later design of
# the same step compiles nothing
_PROGRAMS: dict = {}
FEASIBLE = 1e-5  # largest row shortfall accepted from the solver (N, N*m, rad, m); the 3D evaluator then checks


def design_frontal(
    gait: Gait, config: BipedConfig, *, solver=None, x0=None, log=print, progress: bool = False
) -> tuple[FrontalStep, FrontalDesign]:
    """The frontal design of `gait` (module docstring of `step3d`): (the step problem, its answer).
    FrontalDesignError when the solver ends with a row short by more than FEASIBLE. `progress`:
    a bar on stderr over the compile and the solver's evaluations."""
    import sys

    from tqdm import tqdm

    from biped_drake.gait3d import gait_fingerprint

    key = (config.hash(), gait_fingerprint(gait))
    program = _PROGRAMS.get(key)
    fs = program.fs if program is not None else FrontalStep(config, gait)
    warm = x0 is not None
    x0 = fs.initial_parameters() if x0 is None else np.asarray(x0, float)
    if x0.shape != (fs.layout.size,) or not np.all(np.isfinite(x0)):
        raise FrontalStartError(f"{x0.size} parameters given, the design takes {fs.layout.size} finite numbers")
    bar = tqdm(desc="frontal design: compiling", unit=" evaluations", file=sys.stderr, disable=not progress)
    start = time.perf_counter()
    if program is None:
        program = FrontalProgram(fs)
        program.compile(x0)
        _PROGRAMS[key] = program
    program.evaluations = 0
    compile_s = time.perf_counter() - start
    bar.set_description("frontal design: solving")
    unit = COST_UNITS[config.frontal.cost]

    def tick(J):
        bar.update()
        bar.set_postfix_str(f"SSP cost {J:.4f} {unit}", refresh=False)

    program.on_evaluation = tick
    lb, ub = program.lower_upper()
    x_lo, x_hi = parameter_bounds(fs)
    x0 = np.clip(x0, x_lo, x_hi)

    solver = solver or config.frontal.solver
    start = time.perf_counter()
    try:
        x, result_name = _solve(program, x0, x_lo, x_hi, solver, config.frontal.max_iterations, warm)
    finally:
        bar.close()
    wall = time.perf_counter() - start
    J_phases, g = program.values(x)
    short = np.maximum(lb - g, g - ub)
    worst = int(np.argmax(short))
    design = FrontalDesign(
        x=x,
        J_phases=dict(zip(PHASE_NAMES, map(float, J_phases))),
        solver=solver,
        solver_result=result_name,
        violation=float(max(short[worst], 0.0)),
        worst=row_names(fs, program)[worst],
        evaluations=program.evaluations,
        wall_s=wall,
        compile_s=compile_s,
    )
    log(
        f"frontal design: J {design.J:.4f} {COST_UNITS[config.frontal.cost]} ({', '.join(f'{k} {v:.4f}' for k, v in design.J_phases.items())}), "
        f"{solver} {design.solver_result}, worst row {design.worst} short by {design.violation:.2e}, "
        f"{design.evaluations} evaluations, {wall:.1f} s (compile {compile_s:.1f} s)"
    )
    if design.violation > FEASIBLE:
        raise FrontalDesignError(
            f"3D frontal design: no feasible step ({solver}: {design.solver_result}); "
            f"worst constraint '{design.worst}' short by {design.violation:.3g}",
            design,
        )
    return fs, design


def _solve(
    program: FrontalProgram, x0, x_lo, x_hi, solver: str, max_iterations: int, warm: bool = False
) -> tuple[np.ndarray, str]:
    """(The solver's answer from x0, its verdict): each phase's cost and constraint rows bound to
    only the columns it depends on, so the solver sees the Jacobian's sparsity. `warm`: x0 is a
    designed answer; Ipopt keeps it rather than pushing it off its bounds (IPOPT_WARM_START)."""
    from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
    from pydrake.solvers import IpoptSolver, MathematicalProgram, SnoptSolver, SolverOptions

    from biped_drake.design.optimizer.nlp import SOLVER_OPTIONS

    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(len(x0), "x")
    prog.AddBoundingBoxConstraint(x_lo, x_hi, x)
    base = np.asarray(x0, float)
    for name in PHASE_NAMES:
        c = program.columns[name]
        lo, hi = program.bounds[name]

        def cost(xs, name=name):
            if xs.dtype != object:
                return float(program.phase(name, xs, base)[0][0])
            y, jac = program.phase(name, ExtractValue(xs).ravel(), base)
            return InitializeAutoDiff(y[:1], jac[:1] @ ExtractGradient(xs))[0, 0]

        def rows(xs, name=name):
            if xs.dtype != object:
                return program.phase(name, xs, base)[0][1:]
            y, jac = program.phase(name, ExtractValue(xs).ravel(), base)
            return InitializeAutoDiff(y[1:], jac[1:] @ ExtractGradient(xs)).ravel()

        prog.AddCost(cost, x[c])
        prog.AddConstraint(rows, lo, hi, x[c])
    s = SnoptSolver() if solver == "snopt" else IpoptSolver()
    if not s.available():
        raise RuntimeError(f"solver {solver} is not available in this drake build")
    options = SolverOptions()
    limit = {"snopt": "Major iterations limit", "ipopt": "max_iter"}[solver]
    extra = IPOPT_WARM_START if (warm and solver == "ipopt") else {}
    for k, v in {**SOLVER_OPTIONS[solver], limit: max_iterations, **extra}.items():
        options.SetOption(s.solver_id(), k, v)
    result = s.Solve(prog, np.clip(base, x_lo, x_hi), options)
    return result.GetSolution(x), str(result.get_solution_result())


def row_names(fs: FrontalStep, program: FrontalProgram) -> list[str]:
    """A name per constraint row, in `FrontalStep.evaluate`'s order."""
    names = []
    for phase in PHASE_NAMES:
        lo, _ = program.bounds[phase]
        names.extend(_phase_row_names(fs, phase, len(lo)))
    return names


def _phase_row_names(fs: FrontalStep, phase: str, count: int) -> list[str]:
    rows = fs.design_rows(phase)
    at = [f"{phase} t {t:.3f} s" for t in fs.gait.time[fs.phase_index[phase][rows]]]
    leg = "right" if phase == "DSP2" else "left"
    joints = ("hip yaw", "hip roll", "hip pitch", "knee", "ankle pitch", "ankle roll")
    out = [f"{a}: {leg} {j} torque limit" for a in at for j in joints]
    out += [f"{a}: {name} limit" for a in at for name in fs.names]
    feet = [leg] + ([] if phase == "SSP" else ["right" if leg == "left" else "left"])
    kinds = ("normal force", "CoP sideways (+)", "CoP sideways (-)", "CoP forward (+)", "CoP forward (-)")
    for foot in feet:
        for kind in kinds + ("friction and yaw moment",):
            out += [f"{a}: {foot} foot {kind}" for a in at]
    if phase == "SSP":
        inner = [a for a, keep in zip(at, fs.swing_inner[rows]) if keep]
        held = [f"right_{rigid.LEG_JOINTS[i]}" for i in fs.held_swing]
        out += [f"{a}: swing {j} passive torque" for a in at for j in held]
        out += [f"{a}: swing sole corner {c} clearance" for a in inner for c in range(4)]
        out += [f"{a}: feet apart sideways" for a in inner]
    else:
        out += [f"{a}: passive leg stretch" for a in at]
    if len(out) != count:
        raise AssertionError(f"{phase}: {len(out)} row names for {count} rows")
    return out


def frontal_gait_3d(fs: FrontalStep, design: FrontalDesign):
    """The Gait3D of a solved design on the Gait's whole grid: the motion, the semi-active
    robot's springs, and both modes' torques and foot wrenches from the 3D plant
    (`wrench.joint_torques_3d`: semi-active with the swing leg's motors off in SSP; powered with
    every motor on, no springs and the semi-active robot's foot wrenches, a split it can make)."""
    import jax
    import jax.numpy as jnp

    from biped_drake.design.frontal.wrench import joint_torques_3d
    from biped_drake.gait3d import MODES_3D, Gait3D

    phases = jax.jit(fs.phases)(jnp.asarray(design.x))
    Q, V, A = fs.plant_motion(phases)
    springs = fs.spring_set(design.x)
    plant = fs.handles.plant
    jq = fs.handles.actuated_position_indices()
    jv = np.array([plant.GetJointByName(n, fs.handles.model).velocity_start() for n in fs.names])
    taus, residuals, wrenches, on = {}, {}, {}, {}
    semi, powered = MODES_3D
    for mode in MODES_3D:  # semi-active first: the powered robot walks on its foot wrenches
        given = wrenches[semi] if mode == powered else None
        taus[mode], needed, wrenches[mode], on[mode] = joint_torques_3d(
            fs.handles,
            fs.config,
            fs.gait,
            Q,
            V,
            A,
            mode=mode,
            springs=springs,
            swing_powered=(),
            passive_powered=(),
            wrenches=given,
        )
        residuals[mode] = np.max(np.abs(needed), axis=1)
    a1, h1, a3, h3 = (float(v) for v in fs.posture_rolls(design.x))
    info = {
        "frontal_design": "optimized",
        "frontal_springs": "designed with the step",
        "J": {mode: float(np.trapezoid(np.sum(taus[mode] ** 2, axis=1), fs.gait.time)) for mode in MODES_3D},
        "design_J_phases": design.J_phases,
        "solver": design.solver,
        "solver_result": design.solver_result,
        "evaluations": design.evaluations,
        "wall_s": design.wall_s,
        "compile_s": design.compile_s,
        "posture_rolls_deg": {
            "posture1": {"ankle_roll": math.degrees(a1), "hip_roll": math.degrees(h1)},
            "posture3": {"ankle_roll": math.degrees(a3), "hip_roll": math.degrees(h3)},
        },
        "parameters": [float(v) for v in design.x],
    }
    sway = float(np.ptp(Q[:, 4]) / 2)  # m, the pelvis from over one foot to over the other in a step
    return Gait3D(Q, V, A, Q[:, jq], V[:, jv], taus, residuals, wrenches, on, sway, tuple(fs.names), springs, info)
