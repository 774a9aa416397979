"""One semi-active step as a function of its parameters (the paper's section IV problem).

Parameters: 7th-order polynomial coefficients of the active leg per phase (eq. 16), the active
leg's state at t4, and the spring constants (tied between the legs, PITCH_JOINTS order) and,
optionally, their rest angles; with `optimization.dsp_passive_ankle: powered`, the passive leg's
ankle pitch torque in each DSP (a quintic: its end values and four bumps). Everything else is computed: the swing leg by Gamma_SSP, the
passive leg in double support by Gamma_DSP, the wrenches and torques by eqs. (7) and (9).
With `optimization.swing: powered` (baseline b) every motor is on, the swing hip and knee are eq. (16)'s
polynomials too and the DSP split is the six motors' least-norm torques (`stepmodel.least_norm_split`).
With `optimization.swing_ankle: passive` the swing ankle is integrated with the swing hip and knee
(its motor off in SSP) and lands flat at posture 3: no new parameters, three more posture-3 rows.
`StepShooting.outputs` evaluates a whole batch of parameter vectors at once and returns the
cost J (eq. 15, trapezoid on each phase's grid) and every constraint of section III.
"""

from __future__ import annotations

import copy
import dataclasses as dc
import hashlib

import numpy as np

from biped_drake.config import PITCH_JOINTS, BipedConfig, added_powered_damping, joint_damping
from biped_drake.design.batched.planar import PlanarBiped
from biped_drake.design.batched.stepmodel import (
    BASE,
    LEG_COLS,
    SpringArrays,
    StepModel,
    least_norm_split,
    poly_basis,
    poly_eval,
    ssp_powered,
    ssp_powered_solution,
    ssp_rollout,
    ssp_solution,
    swing_joints,
    wrench_rows,
)
from biped_drake.design.optimizer.steplayout import Layout, PhaseArrays, distinct_rows, ssp_bucket, ssp_fractions
from biped_drake.model.arrays import as_number, einsum, in_chunks, is_jax, set_at, solve, trapezoid, xp_of
from biped_drake.model.motor import smooth_supply_power
from biped_drake.model.springs import SpringSet

# the shooting's own numbers and the motor figures of the electrical cost (`StepShooting.numbers`)
NUMBERS = ("q1", "q3", "q5", "spacing", "weight", "mu", "effort", "clearance", "back_emf_damping")
NUMBERS += ("added_powered_damping", "min_fz", "powered_cost_weight", "durations")
MOTOR_NUMBERS = ("torque_constant_Nm_per_A", "gear_ratio", "gearbox_efficiency", "winding_resistance_ohm")
MOTOR_NUMBERS += ("supply_voltage_V",)
ANKLE_TORQUE_BASIS = [0, 2, 4, 5, 6, 7]  # poly_basis columns: the end values and the four bumps (steplayout)


class StepShooting:
    """The step problem for one config, durations and spring mode."""

    def __init__(
        self,
        config: BipedConfig,
        planar: PlanarBiped,
        postures,
        springs: SpringSet,
        *,
        durations,
        effort_limits,
        free_rest_angles: bool = False,
        free_k_prime: bool = False,
        free_activation: bool = False,
        integration_step: float | None = None,
        dsp_samples: int | None = None,
        exact_steps: dict | None = None,
    ):
        """`exact_steps`: compiled exact-derivative programs shared by the shootings of one
        config (a StepModels'), keyed by what else a shooting's program depends on."""
        o = config.optimization
        self.config = config
        self.model = StepModel(
            planar,
            damping_on=float(joint_damping(config, True)),
            damping_off=float(joint_damping(config, False)),
            ankle_height=config.foot.ankle_height_m,
            ankle_separation=config.timing.ankle_separation_m,
            foot_length=config.foot.length_m,
            passive_swing_ankle=o.swing_ankle == "passive",
        )
        self.postures = postures
        self.springs = springs
        if (free_k_prime or free_activation) and springs.mode != "composite":
            raise ValueError("free k' or activation angles need composite springs")
        self.dsp_ankle_powered = o.dsp_passive_ankle == "powered"
        self.powered_swing = o.swing == "powered"
        self.free_blocks = (free_rest_angles, free_k_prime, free_activation)
        self.layout = Layout(*self.free_blocks, dsp_ankle=self.dsp_ankle_powered, powered_swing=self.powered_swing)
        # motors on in double support, by active leg: that leg's, the passive ankle's if powered, all with a powered swing
        p, a = self.powered_swing, self.dsp_ankle_powered or self.powered_swing
        self.dsp_powered = {
            "left": np.array([True, True, True, p, p, a]),
            "right": np.array([p, p, a, True, True, True]),
        }
        h = integration_step or o.integration_step_s
        # the SSP's knots at fixed fractions of it, the same for every SSP of its bucket (structure);
        # the durations themselves are numbers of the programs (`set_durations`)
        durations = tuple(float(d) for d in durations)
        self.ssp_bucket = ssp_bucket(durations[0])  # s
        self.ssp_fractions = ssp_fractions(durations[0], h)
        self.n_ssp = len(self.ssp_fractions) - 1
        self.n_dsp = dsp_samples or o.dsp_samples
        self.basis_ssp = poly_basis(self.ssp_fractions)
        self.dsp_fractions = np.linspace(0, 1, self.n_dsp)  # each DSP's instants, as fractions of it
        self.basis_dsp = poly_basis(self.dsp_fractions)
        self.basis_ankle = self.basis_dsp[0][:, ANKLE_TORQUE_BASIS]  # (n_dsp, 6)
        self.q1, self.q3, self.q5 = (postures.q_sagittal(i) for i in (1, 3, 5))
        self.spacing = config.timing.ankle_separation_m  # m, ankle to ankle in DSP
        self.weight = planar.mass * 9.81
        self.mu = config.foot.mu_static
        self.effort = float(min(effort_limits))
        self.clearance = o.swing_clearance_m
        self.window = o.liftoff_zmp_window_s
        self.zmp_rule = o.zmp_rule
        self.cost = o.cost
        # baseline b''s cost is a number of the torque cost's programs, not a program of its own
        self.powered_cost_weight = 1.0 if o.cost == "powered_torque_squared" else 0.0
        self.motor = config.motor  # the drive model of the electrical cost
        self.spring_base = SpringArrays.from_spring_set(springs, 1)  # (1, 3) each: what x does not set
        self.back_emf_damping = config.motor.back_emf_damping_Nms_per_rad
        self.added_powered_damping = added_powered_damping(config)
        self.min_fz = o.min_normal_force_fraction * self.weight
        self.zmp_margin = o.zmp_margin_m
        self.set_durations(durations)
        # SSP path constraints: every instant of the fine lift-off steps, then about every 20 ms,
        # both read on the bucket's grid (s), so the rows are fixed fractions of the SSP too
        bucket_grid = self.ssp_fractions * self.ssp_bucket
        stride = max(1, int(round(0.02 / float(np.max(np.diff(bucket_grid))))))
        fine = np.flatnonzero(bucket_grid < 0.1)
        self.ssp_rows = np.unique(np.r_[fine, np.arange(fine[-1], self.n_ssp + 1, stride), self.n_ssp])
        self.ssp_stride = stride
        self._exact_steps = {} if exact_steps is None else exact_steps
        self._exact_key = (  # the step's structure, not its numbers (design.batched.exact.program_key)
            springs.mode,
            self.spring_base.side.tolist(),
            sorted(springs.appended) if springs.mode == "composite" else [],
            self.ssp_bucket,  # the knots' fractions with h; the durations are numbers
            free_rest_angles,
            free_k_prime,
            free_activation,
            h,
            self.n_dsp,
            self.powered_swing,
            self.model.passive_swing_ankle,
        )

    def exact_step(self):
        """The compiled exact-derivative program of this step (`design.batched.exact.ExactStep`), built on
        first use of its setup: traced and compiled once, which JAX's persistent cache then keeps
        across processes. Call it with this shooting's CoP margin."""
        numbers = hashlib.sha256(b"".join(k.encode() + v.tobytes() for k, v in sorted(self.numbers().items())))
        key = (repr(self._exact_key), numbers.hexdigest())
        if key not in self._exact_steps:
            from biped_drake.design.batched.exact import ExactStep

            self._exact_steps[key] = ExactStep(self)
        return self._exact_steps[key]

    # --- numbers -----------------------------------------------------------------------------
    def numbers(self) -> dict[str, np.ndarray]:
        """Every number the step's programs read, by name (float arrays, SI units as their
        attributes'): the planar model's ("planar."), the step model's ("model."), the motor's
        ("motor."), the spring set's where x does not set them ("springs."), and this
        shooting's own. The rest of the step is structure (`design.batched.exact.program_key`)."""
        out = {f"planar.{k}": v for k, v in self.model.pb.numbers().items()}
        out |= {f"model.{k}": v for k, v in self.model.numbers().items()}
        out |= {f"motor.{k}": np.array(getattr(self.motor, k), float) for k in MOTOR_NUMBERS}
        L = self.layout
        for name, block in (("rest", L.rest), ("k_prime", L.k_prime), ("activation", L.activation)):
            if block is None:
                out[f"springs.{name}"] = np.array(getattr(self.spring_base, name)[0], float)
        return out | {k: np.array(getattr(self, k), float) for k in NUMBERS}

    def with_numbers(self, numbers: dict) -> "StepShooting":
        """A shallow copy whose model, planar model, motor, spring set and own numbers carry
        `numbers` (any of `numbers()`'s entries, numpy or JAX values); the structure is shared."""
        unknown = sorted(set(numbers) - set(self.numbers()))
        if unknown:
            raise KeyError(f"not numbers of this step: {unknown}")
        parts = {}
        for name, value in numbers.items():
            part, _, key = name.rpartition(".")
            parts.setdefault(part, {})[key] = value
        st = copy.copy(self)
        st.model = self.model.with_numbers(parts.get("model", {}), self.model.pb.with_numbers(parts.get("planar", {})))
        st.motor = dc.replace(self.motor, **{k: as_number(v) for k, v in parts.get("motor", {}).items()})
        st.spring_base = dc.replace(
            self.spring_base, **{k: as_number(v)[None] for k, v in parts.get("springs", {}).items()}
        )
        for k, v in parts.get("", {}).items():
            if k != "durations":
                setattr(st, k, as_number(v))
        if "durations" in parts.get("", {}):
            st.set_durations(as_number(parts[""]["durations"]))
        return st

    # --- parameters ---------------------------------------------------------------------------
    def initial_parameters(self) -> np.ndarray:
        """Zero polynomial bumps, the t4 state halfway between postures 3 and 5, springs as given."""
        x = np.zeros(self.layout.size)
        d = self.durations[1] + self.durations[2]
        x[self.layout.t4_state] = np.r_[0.5 * (self.q3[3:6] + self.q5[3:6]), (self.q5[3:6] - self.q3[3:6]) / d]
        x[self.layout.k] = [self.springs.stiffness[j] for j in PITCH_JOINTS]
        if self.layout.rest is not None:
            x[self.layout.rest] = [self.springs.rest_rad[j] for j in PITCH_JOINTS]
        if self.layout.k_prime is not None:
            x[self.layout.k_prime] = [self.springs.appended[j].k_prime_Nm_per_rad for j in PITCH_JOINTS]
        if self.layout.activation is not None:
            x[self.layout.activation] = [self.springs.appended[j].activation_rad for j in PITCH_JOINTS]
        return x

    def spring_arrays(self, X) -> SpringArrays:
        B = X.shape[0]
        base = self.spring_base
        xp = xp_of(X, base.rest, base.k_prime, base.activation)
        tiled = [xp.tile(getattr(base, f), (B, 1)) for f in ("k", "rest", "k_prime", "activation")]
        sp = SpringArrays(*tiled, np.tile(base.side, (B, 1)))  # the sides are structure: numpy
        sp.k = X[:, self.layout.k].copy()
        if self.layout.rest is not None:
            sp.rest = X[:, self.layout.rest].copy()
        if self.layout.k_prime is not None:
            sp.k_prime = X[:, self.layout.k_prime].copy()
        if self.layout.activation is not None:
            sp.activation = X[:, self.layout.activation].copy()
        return sp

    def spring_set(self, x) -> SpringSet:
        s = SpringSet(
            self.springs.mode, dict(self.springs.stiffness), dict(self.springs.rest_rad), dict(self.springs.appended)
        )
        for i, j in enumerate(PITCH_JOINTS):
            s.stiffness[j] = float(x[self.layout.k][i])
            if self.layout.rest is not None:
                s.rest_rad[j] = float(x[self.layout.rest][i])
            if self.layout.k_prime is not None:
                s.appended[j] = dc.replace(s.appended[j], k_prime_Nm_per_rad=float(x[self.layout.k_prime][i]))
            if self.layout.activation is not None:
                s.appended[j] = dc.replace(s.appended[j], activation_rad=float(x[self.layout.activation][i]))
        return s

    def set_durations(self, durations) -> None:
        """The phases' durations (SSP, DSP1, DSP2; s): floats, or JAX values in a traced program
        (`numbers()['durations']`), and the grids they scale: the SSP's instants at
        `ssp_fractions` of it (`t_ssp`, its steps `h`), each DSP's `n_dsp` instants at
        `dsp_fractions` of it (`times`). An SSP outside its bucket (`ssp_bucket`) has other knots: a new shooting."""
        if not is_jax(durations) and not any(is_jax(d) for d in durations):
            durations = tuple(float(d) for d in np.ravel(durations))
            if len(durations) != 3 or min(durations) <= 0:
                raise ValueError(f"durations {durations}: three positive phase durations (s)")
            if not self.ssp_bucket / 2 < durations[0] <= self.ssp_bucket:
                raise ValueError(
                    f"SSP {durations[0]} s outside this shooting's bucket ({self.ssp_bucket / 2}, {self.ssp_bucket}] s"
                )
        self.durations = durations
        d1, d2, d3 = durations[0], durations[1], durations[2]
        xp = xp_of(d1, d2, d3)
        self.t_ssp = self.ssp_fractions * d1
        self.h = xp.diff(self.t_ssp)
        self.times = {
            "SSP": self.t_ssp,
            "DSP1": d1 + d2 * self.dsp_fractions,
            "DSP2": d1 + d2 + d3 * self.dsp_fractions,
        }

    # --- the three phases ---------------------------------------------------------------------
    def phase_columns(self) -> dict[str, np.ndarray]:
        """The parameter columns each phase depends on, by phase: its own coefficients and the
        springs, and in double support the t4 state (DSP2's start is DSP1's end, which the
        t4 state fixes exactly: the bumps and their slopes vanish at s = 1) and the passive
        ankle's torque when powered. The batched model computes a phase once per distinct row
        of its columns; the exact derivatives carry only these columns' tangents through it."""
        L = self.layout
        springs = L.spring_columns()
        return {
            "SSP": np.r_[L.columns(L.ssp), L.columns(L.swing), springs],
            "DSP1": np.r_[L.columns(L.dsp1), L.columns(L.t4_state), springs, L.columns(L.dsp1_ankle)],
            "DSP2": np.r_[L.columns(L.dsp2), L.columns(L.t4_state), springs, L.columns(L.dsp2_ankle)],
        }

    def phases(self, X) -> list[PhaseArrays]:
        """The three phases of each parameter row X (B, n), numpy or JAX (`design.batched.exact`)."""
        X = X if is_jax(X) else np.atleast_2d(X)
        sp = self.spring_arrays(X)
        dsp1 = self.dsp_phase("DSP1", X, sp)
        return [self.ssp_phase(X, sp), dsp1, self.dsp_phase("DSP2", X, sp, (dsp1.q[:, -1], dsp1.v[:, -1]))]

    def ssp_phase(self, X, sp) -> PhaseArrays:
        """SSP: left leg from posture 1 to 3, right leg swings (Gamma_SSP)."""
        xp = xp_of(X)
        B = X.shape[0]
        m = self.model
        zero = np.zeros((B, 3))
        xq = xp_of(X, self.q1, self.q3)
        th, thd, thdd = poly_eval(
            self.basis_ssp,
            xq.tile(self.q1[3:6], (B, 1)),
            zero,
            xq.tile(self.q3[3:6], (B, 1)),
            zero,
            X[:, self.layout.ssp].reshape(B, 3, 4),
            self.durations[0],
        )
        first, inverse = distinct_rows(X, self.phase_columns()["SSP"])
        sub = sp.rows(first)
        if self.powered_swing:  # every motor on; the swing hip and knee's polynomials (eq. 16)
            swing = (self.basis_ssp, self.q1[6:8], self.q3[6:8], X[first][:, self.layout.swing], self.durations[0])
            solution = ssp_powered_solution(m, th[first], thd[first], thdd[first], swing, sub)
        else:
            n = swing_joints(m)  # the swing hip and knee, and the ankle when passive
            x0 = xq.tile(xq.concatenate([self.q1[6 : 6 + n], np.zeros(n)]), (len(first), 1))
            Xs = ssp_rollout(m, th[first], thd[first], thdd[first], x0, self.h, sub)
            grid = (th[first], thd[first], thdd[first], Xs)
            solution = in_chunks(lambda *arrays: ssp_solution(m, *arrays, sub), grid)
        q, v, a, F, tau = (arr[inverse] for arr in solution)
        ph = PhaseArrays(
            "SSP", self.times["SSP"], q, v, a, F, xp.zeros_like(F), tau, ssp_powered(m) | self.powered_swing
        )
        ph.spring_tau = sp.torque(ph.q[..., 3:])
        return ph

    def dsp_phase(self, name, X, sp, start=None) -> PhaseArrays:
        """DSP1: the left leg active from posture 3 to the t4 state, the right leg passive on its
        foot at +s. DSP2: the right leg active from `start` = (q4, v4) (B, 9), DSP1's end, to
        posture 5, the left leg passive."""
        L = self.layout
        first, inverse = distinct_rows(X, self.phase_columns()[name])
        n = len(first)
        zero = np.zeros((n, 3))
        xp = xp_of(X, self.q3, self.q5)
        if name == "DSP1":
            s4 = X[first][:, L.t4_state]
            ends = (xp.tile(self.q3[3:6], (n, 1)), zero, s4[:, :3], s4[:, 3:])
            block, active, feet_y, ankle, duration = (
                L.dsp1,
                "left",
                (0.0, self.spacing),
                L.dsp1_ankle,
                self.durations[1],
            )
        else:
            q4, v4 = start
            ends = (q4[first][:, 6:9], v4[first][:, 6:9], xp.tile(self.q5[6:9], (n, 1)), zero)
            block, active, feet_y, ankle, duration = (
                L.dsp2,
                "right",
                (self.spacing, 0.0),
                L.dsp2_ankle,
                self.durations[2],
            )
        th, thd, thdd = poly_eval(self.basis_dsp, *ends, X[first][:, block].reshape(n, 3, 4), duration)
        arrays = [
            None if a is None else a[inverse]
            for a in self._dsp(th, thd, thdd, active, *feet_y, sp.rows(first), self._ankle(X[first], L.columns(ankle)))
        ]
        ph = PhaseArrays(name, self.times[name], *arrays[:6], self.dsp_powered[active], arrays[6])
        ph.spring_tau = sp.torque(ph.q[..., 3:])
        return ph

    def _ankle(self, X, cols):
        """The passive ankle's motor torque on the DSP grid (B, n_dsp), N*m; None when unpowered."""
        return None if len(cols) == 0 else X[:, cols] @ self.basis_ankle.T

    def _dsp(self, th, thd, thdd, active, active_y, passive_y, sp, ankle_torque=None):
        """Gamma_DSP and eqs. (7), (9): both feet flat and still, the passive joints torque-free
        but for `ankle_torque` (B, n) at the passive ankle pitch when its motor is on. Every grid
        point on its own (in chunks of points when traced: `model.arrays.in_chunks`)."""

        def points(th, thd, thdd, ankle_torque):
            return self._dsp_points(th, thd, thdd, active, active_y, passive_y, sp, ankle_torque)

        return in_chunks(points, (th, thd, thdd, ankle_torque))

    def _dsp_points(self, th, thd, thdd, active, active_y, passive_y, sp, ankle_torque=None):
        m = self.model
        passive = "right" if active == "left" else "left"
        ca, cp = LEG_COLS[active], LEG_COLS[passive]
        xp = xp_of(th, thd, thdd)
        shape = th.shape[:-1]
        q = set_at(xp.zeros(shape + (9,)), (..., ca), th)
        q = set_at(q, (..., BASE), m.base_from_stance(th, active_y))
        passive_q, reach = m.leg_to_foot(q[..., BASE], passive_y)
        q = set_at(q, (..., cp), passive_q)
        frames = m.pb.frames(q)
        JA, _ = m.contact_jacobian(q, active, frames)
        JP, _ = m.contact_jacobian(q, passive, frames)
        v = set_at(xp.zeros(q.shape), (..., ca), thd)
        v = m.solve_unknown(JA, xp.zeros(shape + (3,)), v, BASE)
        v = m.solve_unknown(JP, xp.zeros(shape + (3,)), v, cp)
        a = set_at(xp.zeros(q.shape), (..., ca), thdd)
        a = m.solve_unknown(JA, m.contact_bias(q, v, active, frames), a, BASE)
        a = m.solve_unknown(JP, m.contact_bias(q, v, passive, frames), a, cp)
        r = wrench_rows(m, q, v, a, sp, self.dsp_powered[active])
        if self.powered_swing:  # every motor on: the split of least |tau|^2
            FA, FP, tau = least_norm_split(JA, JP, r, ca, cp)
        else:
            if ankle_torque is not None:
                r = set_at(r, (..., cp[2]), r[..., cp[2]] - ankle_torque)
            FP = solve(xp.swapaxes(JP[..., :, cp], -1, -2), r[..., cp][..., None])[..., 0]
            r = r - einsum("...ji,...j->...i", JP, FP)
            FA = solve(xp.swapaxes(JA[..., :, BASE], -1, -2), r[..., BASE][..., None])[..., 0]
            r = r - einsum("...ji,...j->...i", JA, FA)
            tau = set_at(r[..., 3:], (..., cp - 3), 0.0)  # zero by construction (solved above); keep exact zeros
            if ankle_torque is not None:
                tau = set_at(tau, (..., cp[2] - 3), ankle_torque)
        fl, fr = (FA, FP) if active == "left" else (FP, FA)
        return q, v, a, fl, fr, tau, reach

    # --- cost and constraints -----------------------------------------------------------------
    def cost_rate(self, ph: PhaseArrays) -> np.ndarray:
        """The cost's integrand (B, n) on a phase's grid: |tau_a|^2 of the drivers that are on
        (N^2 m^2, eq. 15); with `optimization.cost: electrical` their supply power (W) through
        the drive model, of the torque they deliver (tau less the back-EMF damping b_e w); with
        `powered_torque_squared` |tau|^2 of all six motors of the same motion with the springs
        removed and every driver on (baseline b', the powered robot's best gait of this family)."""
        if self.cost == "electrical":
            w = ph.v[..., 3:][..., ph.powered]
            delivered = ph.tau[..., ph.powered] - self.back_emf_damping * w
            return xp_of(w).sum(smooth_supply_power(delivered, w, self.motor), axis=-1)
        xp = xp_of(ph.tau)
        own = xp.sum(ph.tau[..., ph.powered] ** 2, axis=-1)
        # the same motion, springs removed, every driver on; w = powered_cost_weight is 0 or 1,
        # so the sum is one of the two terms exactly
        unpowered = (~ph.powered).astype(float)
        tau = ph.tau - ph.spring_tau + self.added_powered_damping * ph.v[..., 3:] * unpowered
        w = self.powered_cost_weight
        return (1.0 - w) * own + w * xp.sum(tau**2, axis=-1)

    def cost_curvature(self, x, step: float = 1e-6) -> np.ndarray:
        """The Gauss-Newton diagonal of eq. (15)'s cost at x (n,): 2 * the integral over every
        phase of |d tau_a / d x_i|^2 (the drivers that are on), by forward differences in one
        batched call; in N^2 m^2 s per unit of x_i squared. The optimizer's variable scale
        (`optimization.variable_scaling`), whatever the cost: a preconditioner, not a model."""
        x = np.asarray(x, float)
        phases = self.phases(np.vstack([x, x + step * np.eye(len(x))]))
        curvature = np.zeros(len(x))
        for ph in phases:
            d_tau = (ph.tau[1:, :, ph.powered] - ph.tau[:1, :, ph.powered]) / step
            curvature += 2.0 * trapezoid(np.sum(d_tau**2, axis=-1), ph.time)
        return curvature

    def outputs(self, X, *, enforce_zmp: bool = True):
        """(J (B,), constraints g (B, m), lower (m,), upper (m,), names) for parameters X (B, n)."""
        return self.constraints_from_phases(self.phases(X), enforce_zmp=enforce_zmp)

    def constraints_from_phases(self, phases, *, enforce_zmp: bool = True):
        xp = xp_of(phases[0].q)
        B = phases[0].q.shape[0]
        J = 0.0
        g, lo, names = [], [], []

        up = []

        def add(name, values, lower, upper=np.inf):
            values = values.reshape(B, -1)
            g.append(values)
            lo.append(np.full(values.shape[1], lower))
            up.append(np.full(values.shape[1], upper))
            names.extend([name] * values.shape[1])

        for ph in phases:
            J += trapezoid(self.cost_rate(ph), ph.time)
            k = self.ssp_rows if ph.name == "SSP" else slice(None)
            add(f"{ph.name}: torque limit", self.effort - xp.abs(ph.tau[:, k][..., ph.powered]), 0.0)
            for leg, f in (("left", ph.f_left), ("right", ph.f_right)):
                if ph.name == "SSP" and leg == "right":
                    continue
                f = f[:, k]
                t = ph.time[k]
                add(f"{ph.name}: {leg} normal force", f[..., 2] - self.min_fz, 0.0)
                add(f"{ph.name}: {leg} friction", 0.95 * self.mu * f[..., 2] - xp.abs(f[..., 1]), 0.0)
                if ph.name == "SSP" or self.zmp_rule == "per_foot":
                    # CoP inside the sole, as a wrench inequality: |m_x - h f_y| <= (L/2) f_z (N*m)
                    margin = (self.model.foot_half - self.zmp_margin) * f[..., 2] - xp.abs(
                        f[..., 0] - self.model.ankle_z * f[..., 1]
                    )
                    if ph.name == "SSP":
                        margin = xp.where(t[None, :] < self.window, 1.0, margin)
                    add(f"{ph.name}: {leg} centre of pressure", margin, 0.0 if enforce_zmp else -np.inf)
            if ph.name != "SSP" and self.zmp_rule == "support_polygon":
                # ZMP of both feet inside [rear heel, front toe] (the paper's criterion), N*m
                moment, fz = 0.0, 0.0
                for y, f in ((0.0, ph.f_left), (self.spacing, ph.f_right)):
                    moment = moment + y * f[..., 2] + f[..., 0] - self.model.ankle_z * f[..., 1]
                    fz = fz + f[..., 2]
                lo_y = -self.model.foot_half + self.zmp_margin
                hi_y = self.spacing + self.model.foot_half - self.zmp_margin
                margin = xp.minimum(moment - lo_y * fz, hi_y * fz - moment)
                add(f"{ph.name}: ZMP in the support polygon", margin, 0.0 if enforce_zmp else -np.inf)
            if ph.reach is not None:
                add(f"{ph.name}: passive leg reach", 0.995 - ph.reach, 0.0)
        ssp = phases[0]
        if not self.powered_swing:  # a powered swing is at posture 3 at rest by construction; its torques free at t4
            n = 6 + swing_joints(self.model)  # a passive swing ankle lands flat: its angle and rate too
            end = xp.concatenate([ssp.q[:, -1, 6:n] - self.q3[6:n], ssp.v[:, -1, 6:n]], axis=-1)
            add("SSP: swing leg at posture 3 (angle, rate)", end, 0.0, 0.0)
            # a motor on through the hand-over keeps its torque continuous at t4 (N*m)
            on = phases[1].powered & phases[2].powered
            add("DSP2: torque continuous at t4", phases[2].tau[:, 0, on] - phases[1].tau[:, -1, on], 0.0, 0.0)
        alpha, origins, _ = self.model.pb.frames(ssp.q)
        foot = self.model.foot["right"]
        s = self.ssp_fractions / self.ssp_fractions[-1]  # fixed fractions: the SSP's t / (t3 - t1)
        if self.model.passive_swing_ankle:  # the foot pitches: its heel and toe, each (m)
            pitch, ankle = alpha[..., foot], origins[..., foot, 1]
            corners = [
                ankle + e * self.model.foot_half * xp.sin(pitch) - self.model.ankle_z * xp.cos(pitch) for e in (-1, 1)
            ]
        else:  # the foot level: its sole (m)
            corners = [origins[..., foot, 1] - self.model.ankle_z]
        for sole in corners:
            clear = (sole - self.clearance * np.sin(np.pi * s) ** 2)[:, 1:-1]
            add("SSP: swing foot clearance", clear[:, :: max(1, self.ssp_stride // 2)], 0.0)
        G = xp.concatenate(g, axis=1)
        lower = np.concatenate(lo)
        upper = np.concatenate(up)
        return J, G, lower, upper, names
