"""The 3D step as a function of its frontal parameters (footnote 1: the frontal plane designed
as section IV designs the sagittal one), on a fixed sagittal step.

The sagittal Gait fixes the pitch joints of the active leg and the sagittal swing; its time grid
is the 3D step's. The parameters x (`FrontalLayout`):
- the active leg's ankle roll and hip roll as 7th-order polynomials per phase (eq. 16), from
  posture 1 to 3 in SSP, from posture 3 to the t4 state in DSP1 (the left leg), and in DSP2 the
  right leg's from where DSP1 leaves it at t4 (value and rate) to posture 5, posture 1 mirrored;
  its hip yaw too in DSP2 (zero in SSP and DSP1 and at posture 5: the leg starts its stance
  square). The postures' rolls are parameters, or Table II's (`frontal.table_ii_rolls`).
- the swing leg's six joints in SSP: the sagittal swing (hip and knee passive, the ankle's level
  foot) moved onto the 3D step's lift-off and landing states (angles and rates) by a cubic blend, plus a correction
  s^2 (1 - s)^2 sum_k c_k b_k(s) per joint (b_k Bernstein) that keeps both states; its motion must
  be the one its springs and the dynamics make (eq. 5): the torque each of its unpowered joints
  still needs stays within `frontal.passive_torque_tolerance_Nm` at every SSP instant;
- the frontal springs: hip roll, ankle roll and hip yaw stiffness and rest angle (the left leg's;
  the right's mirrored).
Everything else follows: the pelvis from the active foot by forward kinematics; in double support
the passive leg by closed-form inverse kinematics onto its fixed foot (Gamma_DSP, eq. 6) and its
foot's wrench from its six torque-free joints (eq. 7); the active foot's wrench from the whole
robot's momentum (eq. 9); the active motors' torques (eq. 3). Continuity (10)-(11) and
periodicity hold by construction. The constraints: every loaded foot's wrench one a flat foot can
make (normal force, centre of pressure inside the sole on both axes, friction with the yaw moment),
the swing sole's four corners above the clearance rule, the feet apart, joint and torque limits,
the passive leg's stretch, and the swing's passive torque. The cost: eq. (15) over the motors that
are on, or their supply energy (`optimization.cost`).
"""

from __future__ import annotations

import math

import numpy as np

from biped_drake.choices import LEGS, STEP_PHASES
from biped_drake.config import BipedConfig, joint_damping
from biped_drake.design.batched import exact as _jax_setup  # noqa: F401 - JAX in float64 on the CPU
from biped_drake.design.batched.stepmodel import poly_basis
from biped_drake.design.frontal import rigid
from biped_drake.gait import Gait
from biped_drake.model.motor import smooth_supply_power
from biped_drake.model.springs import SpringSet

FRONTAL_KINDS = ("hip_roll", "ankle_roll", "hip_yaw")  # the springs this design sets
ROLLS = ("ankle_roll", "hip_roll")  # the active leg's polynomial joints (eq. 16), SSP and DSP1
DSP2_JOINTS = ("ankle_roll", "hip_roll", "hip_yaw")  # and DSP2's (the right leg starts it rotated by IK)
BUMPS = 4  # free coefficients of a 7th-order polynomial with both ends given (stepmodel.poly_basis)
PHASE_NAMES = STEP_PHASES
STANCE_PITCH = ("hip_pitch", "knee", "ankle_pitch")  # the SSP stance leg's joints a joint design corrects


def leg_index(kind: str) -> int:
    return rigid.LEG_JOINTS.index(kind)


class FrontalLayout:
    """Where each block of the frontal parameter vector lives."""

    def __init__(self, correction_degree: int, free_postures: bool, stance_degree: int = -1):
        sizes = [
            ("postures", 4 if free_postures else 0),  # left ankle roll, hip roll at posture 1, then 3 (rad)
            ("ssp", len(ROLLS) * BUMPS),
            ("stance", len(STANCE_PITCH) * (stance_degree + 1)),  # rad, the SSP stance leg's pitch corrections
            ("dsp1", len(ROLLS) * BUMPS),
            ("t4", 2 * len(ROLLS)),  # left ankle roll, hip roll at t4 (rad), then their rates (rad/s)
            ("dsp2", len(DSP2_JOINTS) * BUMPS),
            ("swing", 6 * (correction_degree + 1)),  # rad, per LEG_JOINTS joint of the swing leg
            ("springs", 2 * len(FRONTAL_KINDS)),  # per FRONTAL_KINDS: stiffness (N*m/rad), rest angle (rad)
        ]
        at = 0
        for name, n in sizes:
            setattr(self, name, slice(at, at + n))
            at += n
        self.size = at
        self.degree = correction_degree
        self.stance_degree = stance_degree
        self.free_postures = free_postures


def bernstein_corrections(s, duration, degree):
    """(3, n, degree + 1): value, d/dt, d2/dt2 of s^2 (1 - s)^2 b_k(s), b_k the Bernstein
    polynomials of `degree` (zero with zero rate at both ends)."""
    s = np.asarray(s, float)
    out = np.zeros((3, len(s), degree + 1))
    w = np.poly1d([1.0, -2.0, 1.0, 0.0, 0.0])  # s^2 (1 - s)^2
    for k in range(degree + 1):
        b = math.comb(degree, k) * np.poly1d([1.0] + [0.0] * k) * np.poly1d([-1.0, 1.0]) ** (degree - k)
        p = w * b
        out[0, :, k], out[1, :, k], out[2, :, k] = p(s), p.deriv()(s) / duration, p.deriv(2)(s) / duration**2
    return out


def hermite(s, duration):
    """(3, n, 4): value, d/dt, d2/dt2 of the cubic Hermite basis for [p0, v0, p1, v1] (rates in /s)."""
    s = np.asarray(s, float)
    polys = [np.poly1d([2, -3, 0, 1.0]), np.poly1d([1, -2, 1, 0.0]) * duration, np.poly1d([-2, 3, 0, 0.0])]
    polys.append(np.poly1d([1, -1, 0, 0.0]) * duration)
    out = np.zeros((3, len(s), 4))
    for i, p in enumerate(polys):
        out[0, :, i], out[1, :, i], out[2, :, i] = p(s), p.deriv()(s) / duration, p.deriv(2)(s) / duration**2
    return out


def polynomial(basis, duration, p0, v0, p1, v1, bumps):
    """(value, rate, acceleration), each (n, J): eq. (16)'s polynomials (`stepmodel.poly_basis`
    basis (3, n, 8)) from (p0, v0) to (p1, v1), (J,) each, with bumps (J, 4)."""
    import jax.numpy as jnp

    coef = jnp.concatenate([p0[:, None], (v0 * duration)[:, None], p1[:, None], (v1 * duration)[:, None], bumps], 1)
    out = jnp.einsum("dnk,jk->dnj", basis, coef)
    return out[0], out[1] / duration, out[2] / duration**2


def mirrored(q6):
    """A leg's LEG_JOINTS angles on the other leg: the frontal joints negated (their axes point the
    same way on both legs), the pitch joints kept."""
    sign = np.array([-1.0, -1.0, 1.0, 1.0, 1.0, -1.0])
    return q6 * sign


class FrontalStep:
    """The 3D step problem on one sagittal Gait (module docstring): `phase_rows(x, name)` gives a
    phase's cost and constraint rows as JAX functions of the parameters x."""

    def __init__(self, config: BipedConfig, gait: Gait):
        from biped_drake.model.plant import make_biped_plant

        if gait.springs.mode == "composite":
            raise ValueError("the frontal design takes a sagittal step with linear springs")
        self.config, self.gait, self.options = config, gait, config.frontal
        options = self.options
        self.handles = handles = make_biped_plant(config, dim="3d", springs="none")
        self.tree = tree = rigid.Tree.from_plant(handles)
        self.layout = FrontalLayout(
            options.correction_degree, not options.table_ii_rolls, options.stance_pitch_correction_degree
        )
        self.names = tree.joint_names
        self.cols = {leg: tree.leg_joints[leg] for leg in LEGS}
        self.phase_index = {p: np.flatnonzero(gait.phase == i) for i, p in enumerate(PHASE_NAMES)}
        t1, t3, t4, t5 = (float(t) for t in gait.phase_times)
        self.durations = {"SSP": t3 - t1, "DSP1": t4 - t3, "DSP2": t5 - t4}
        self.s = {p: (gait.time[idx] - gait.time[idx[0]]) / self.durations[p] for p, idx in self.phase_index.items()}
        self.poly = {p: poly_basis(self.s[p]) for p in PHASE_NAMES}
        self.correction = bernstein_corrections(self.s["SSP"], self.durations["SSP"], options.correction_degree)
        self.stance_correction = bernstein_corrections(
            self.s["SSP"], self.durations["SSP"], max(options.stance_pitch_correction_degree, 0)
        )
        self.blend = {p: hermite(self.s[p], self.durations[p]) for p in ("SSP", "DSP2")}
        self.pitch = self._sagittal_pitch()
        self.feet = self._feet()
        f = config.foot
        self.half_width, self.half_length = f.width_m / 2, f.length_m / 2
        self.ankle_height = f.ankle_height_m
        self.sole = np.array(
            [[sx * self.half_width, sy * self.half_length, -self.ankle_height] for sx in (-1, 1) for sy in (-1, 1)]
        )
        self.mu = f.mu_static
        self.weight = float(np.sum(tree.mass)) * 9.81
        o = config.optimization
        self.min_fz = o.min_normal_force_fraction * self.weight
        self.margin = o.zmp_margin_m
        self.clearance = o.swing_clearance_m
        self.cost = options.cost
        self.motor = config.motor
        self.effort = np.asarray(handles.effort_limits(), float)
        self.back_emf = config.motor.back_emf_damping_Nms_per_rad
        self.damping = {on: float(joint_damping(config, on)) for on in (True, False)}
        plant = handles.plant
        joints = [plant.GetJointByName(n, handles.model) for n in self.names]
        self.q_lo = np.array([j.position_lower_limits()[0] for j in joints]) + options.joint_limit_margin_rad
        self.q_hi = np.array([j.position_upper_limits()[0] for j in joints]) - options.joint_limit_margin_rad
        self.pitch_springs = {
            k: (gait.springs.stiffness[k], gait.springs.rest_rad[k]) for k in ("hip_pitch", "knee", "ankle_pitch")
        }
        # the swing joints held to their passive dynamics (eq. 5), as positions in LEG_JOINTS
        self.held_swing = np.array([i for i, k in enumerate(rigid.LEG_JOINTS) if k not in options.switched_off_swing])
        self.swing_inner = (self.s["SSP"] > 0) & (self.s["SSP"] < 1)

    # --- the fixed sagittal step --------------------------------------------------------------
    def _sagittal_pitch(self) -> dict:
        """Per leg: the sagittal Gait's pitch joints in LEG_JOINTS columns (N, 6) (zero at the
        frontal ones), their rates and accelerations, 3D plant convention."""
        from biped_drake.gait import JOINT_ORDER

        out = {}
        for leg in LEGS:
            q, v, a = (np.zeros((len(self.gait.time), 6)) for _ in range(3))
            for k, name in enumerate(JOINT_ORDER):
                if name.startswith(leg):
                    c = leg_index(name[len(leg) + 1 :])
                    q[:, c], v[:, c], a[:, c] = self.gait.q[:, 3 + k], self.gait.v[:, 3 + k], self.gait.a[:, 3 + k]
            out[leg] = (q, v, a)
        return out

    def _feet(self) -> dict:
        """World poses (R, p) of the feet where they stand: the left foot through the step, the
        right foot before lift-off (posture 1) and after landing (posture 3); flat and square,
        under their hips, at the sagittal Gait's forward places."""
        from biped_drake.design.frontal.builder import foot_track_m
        from biped_drake.gait import initial_positions

        plant, model = self.handles.plant, self.handles.model
        ctx = plant.CreateDefaultContext()
        out = {}
        for name, leg, i in (
            ("left", "left", 0),
            ("right_rear", "right", 0),
            ("right_front", "right", self.phase_index["DSP1"][0]),
        ):
            plant.SetPositions(ctx, initial_positions(self.handles, self.gait, int(i)))
            X = plant.CalcRelativeTransform(ctx, plant.world_frame(), plant.GetFrameByName(f"{leg}_foot", model))
            p = np.array(X.translation())
            if (
                not np.allclose(X.rotation().matrix(), np.eye(3), atol=1e-6)
                or abs(p[2] - self.config.foot.ankle_height_m) > 1e-6
            ):
                raise ValueError(f"the sagittal Gait's {name.replace('_', ' ')} foot is not flat on the floor")
            p[0] = foot_track_m(self.config) * (-1.0 if leg == "left" else 1.0)
            out[name] = (np.eye(3), p)
        return out

    def initial_parameters(self, roll_deg: float = 12.0) -> np.ndarray:
        """A start: the legs parallel at `roll_deg` of roll at postures 1 and 3, no bumps, the
        t4 state halfway, no swing correction, soft frontal springs at rest where the legs stand."""
        L = self.layout
        x = np.zeros(L.size)
        r = math.radians(roll_deg)
        if L.free_postures:
            x[L.postures] = [r, -r, r, -r]
        a1, h1, a3, h3 = self.posture_rolls(x)
        T = self.durations["DSP1"] + self.durations["DSP2"]
        x[L.t4] = [0.5 * (a3 - a1), 0.5 * (h3 - h1), -(a1 + a3) / T, -(h1 + h3) / T]
        springs = {"hip_roll": (0.5, -r), "ankle_roll": (0.2, r), "hip_yaw": (0.2, 0.0)}
        x[L.springs] = np.ravel([springs[k] for k in FRONTAL_KINDS])
        return x

    def posture_rolls(self, x):
        """(a1, h1, a3, h3): the left leg's ankle roll and hip roll at postures 1 and 3 (rad)."""
        if self.layout.free_postures:
            return tuple(x[self.layout.postures][i] for i in range(4))
        p1, p3 = self.config.postures.posture1, self.config.postures.posture3
        # Table II's magnitudes; the signs of the legs leaning over the left foot (pelvis to the left)
        return tuple(
            s * math.radians(v)
            for s, v in (
                (1, p1.theta1_roll_deg),
                (-1, p1.theta3_roll_deg),
                (1, p3.theta1_roll_deg),
                (-1, p3.theta3_roll_deg),
            )
        )

    def frontal_springs(self, x):
        """{kind: (stiffness N*m/rad, the left leg's rest angle rad)} of the FRONTAL_KINDS."""
        v = x[self.layout.springs]
        return {k: (v[2 * i], v[2 * i + 1]) for i, k in enumerate(FRONTAL_KINDS)}

    def spring_set(self, x) -> SpringSet:
        """The semi-active robot's springs: the sagittal Gait's pitch springs and these frontal ones."""
        fr = {k: (float(a), float(b)) for k, (a, b) in self.frontal_springs(np.asarray(x, float)).items()}
        g = self.gait.springs
        return SpringSet(
            g.mode,
            g.stiffness | {k: fr[k][0] for k in fr},
            g.rest_rad | {k: fr[k][1] for k in fr},
            dict(g.appended),
        )

    # --- the motion ---------------------------------------------------------------------------
    def _spring_torque(self, x, leg, q6):
        """(6,) N*m: tau_k = k (q - rest) at a leg's LEG_JOINTS (rest mirrored on the right)."""
        import jax.numpy as jnp

        fr = self.frontal_springs(x)
        sign = -1.0 if leg == "right" else 1.0
        k, rest = [], []
        for kind in rigid.LEG_JOINTS:
            if kind in fr:
                k.append(fr[kind][0])
                rest.append(sign * fr[kind][1])
            else:
                k.append(self.pitch_springs[kind][0])
                rest.append(self.pitch_springs[kind][1])
        return jnp.stack(k) * (q6 - jnp.stack(rest))

    def _config(self, name, u):
        """(R0, p0, q12, stretch): the configuration of phase `name` from its inputs u (the
        active leg's six angles; in SSP then the swing leg's six)."""
        import jax.numpy as jnp

        tree = self.tree
        if name == "SSP":
            R0, p0 = rigid.pelvis_from_foot(tree, "left", *self.feet["left"], u[:6])
            return R0, p0, jnp.concatenate([u[:6], u[6:]]), jnp.asarray(0.0)
        active, passive, foot_a, foot_p = (
            ("left", "right", "left", "right_front") if name == "DSP1" else ("right", "left", "right_front", "left")
        )
        R0, p0 = rigid.pelvis_from_foot(tree, active, *self.feet[foot_a], u)
        qp, stretch = rigid.leg_inverse(tree, passive, R0, p0, *self.feet[foot_p])
        q12 = jnp.concatenate([u, qp]) if active == "left" else jnp.concatenate([qp, u])
        return R0, p0, q12, stretch

    def _jets(self, name, u, du, ddu):
        """The configuration of phase `name` at one instant and its motion: ((R0, p0, q12,
        stretch), the pelvis's angular velocity, angular acceleration and acceleration (world),
        joint rates dq (12,) and accelerations ddq (12,)), from the inputs u and their first
        two time derivatives (jvp of `_config` along time). ddu None: no accelerations (None)."""
        import jax

        def cfg(u):
            R0, p0, q, _ = self._config(name, u)
            return R0, p0, q

        if ddu is None:
            config = self._config(name, u)
            _, (dR, dp, dq) = jax.jvp(cfg, (u,), (du,))
            return config, (rigid.vee(dR @ config[0].T), None, None), dp, dq, None

        def rate(u):
            return jax.jvp(cfg, (u,), (du,))[1]

        config = self._config(name, u)
        _, (dR, dp, dq) = jax.jvp(cfg, (u,), (du,))
        _, curvature = jax.jvp(rate, (u,), (du,))
        _, along = jax.jvp(cfg, (u,), (ddu,))
        ddR, ddp, ddq = (a + b for a, b in zip(curvature, along))
        R0 = config[0]
        pelvis = (rigid.vee(dR @ R0.T), rigid.vee(ddR @ R0.T), ddp)
        return config, pelvis, dp, dq, ddq

    def _instant(self, x, name, u, du, ddu):
        """One instant of phase `name`: its torques, wrenches and kinematic outputs (a dict)."""
        import jax.numpy as jnp

        tree = self.tree
        (R0, p0, q, stretch), (w0, dw0, a0), dp0, dq, ddq = self._jets(name, u, du, ddu)
        req, (m_total, f_total), axes, origins, R, p = rigid.joint_torques(tree, R0, p0, w0, dw0, a0, q, dq, ddq)
        active = "right" if name == "DSP2" else "left"
        passive = "left" if active == "right" else "right"
        ca, cp = self.cols[active], self.cols[passive]
        on, off = self.damping[True], self.damping[False]
        spring = {leg: self._spring_torque(x, leg, q[self.cols[leg]]) for leg in LEGS}
        passive_load = req[cp] + off * dq[cp] + spring[passive]  # its joints' torque but for the floor's
        foot_a = p[tree.foot[active]]
        out = {"q": q, "dq": dq, "ddq": ddq, "stretch": stretch, "pelvis": (R0, p0, w0, dp0, dw0, a0)}
        if name == "SSP":
            out["residual"] = passive_load  # the torque the swing leg's unpowered joints still need
            F_p = None
        else:
            foot_p = p[tree.foot[passive]]
            A = rigid.wrench_map(tree, passive, axes, origins, foot_p)
            F_p = jnp.linalg.solve(A, passive_load)  # eq. (7): the passive joints torque-free
            m_total = m_total - (F_p[:3] + jnp.cross(foot_p, F_p[3:]))
            f_total = f_total - F_p[3:]
        F_a = jnp.concatenate([m_total - jnp.cross(foot_a, f_total), f_total])  # eq. (9), at the active ankle
        A_a = rigid.wrench_map(tree, active, axes, origins, foot_a)
        out["u"] = req[ca] - A_a @ F_a + on * dq[ca] + spring[active]  # eq. (3): the active motors
        out["F_active"], out["F_passive"] = F_a, F_p
        if name == "SSP":
            R_sw, p_sw = R[tree.foot["right"]], p[tree.foot["right"]]
            out["corners_z"] = (p_sw[None, :] + self.sole @ R_sw.T)[:, 2]
            out["feet_dx"] = p_sw[0] - foot_a[0]
        return out

    def _active_leg(self, leg, idx, rolls):
        """The active leg's (n, 6) angles, rates and accelerations at instants idx: the sagittal
        pitch joints, and `rolls` {LEG_JOINTS column: (value, rate, acceleration)}."""
        import jax.numpy as jnp

        q, v, a = (jnp.asarray(arr[idx]) for arr in self.pitch[leg])
        for j, (r, dr, ddr) in rolls.items():
            q, v, a = q.at[:, j].set(r), v.at[:, j].set(dr), a.at[:, j].set(ddr)
        return q, v, a

    def _boundary(self, x, instant: str):
        """(q12, dq12) of the robot at t3 (posture 3), t4 or t5 (posture 5), from the parameters
        that fix it: the active leg's state there, the passive leg's by inverse kinematics."""
        import jax.numpy as jnp

        a1, h1, a3, h3 = self.posture_rolls(x)
        ia, ih = leg_index("ankle_roll"), leg_index("hip_roll")
        if instant == "t5":  # the right leg active at posture 1 mirrored, at rest
            i, name, leg = self.phase_index["DSP2"][-1], "DSP2", "right"
            values, rates = mirrored(jnp.zeros(6).at[ia].set(a1).at[ih].set(h1)), jnp.zeros(6)
            values = values.at[leg_index("hip_yaw")].set(0.0)
        else:
            i = self.phase_index["DSP1"][0 if instant == "t3" else -1]
            name, leg = "DSP1", "left"
            t4 = x[self.layout.t4]
            roll, rate = (jnp.stack([a3, h3]), jnp.zeros(2)) if instant == "t3" else (t4[:2], t4[2:])
            values = jnp.zeros(6).at[ia].set(roll[0]).at[ih].set(roll[1])
            rates = jnp.zeros(6).at[ia].set(rate[0]).at[ih].set(rate[1])
        q, v, _ = (jnp.asarray(arr[i]) for arr in self.pitch[leg])
        keep = np.array([leg_index(k) for k in ("hip_pitch", "knee", "ankle_pitch")])
        u = values.at[keep].set(q[keep])
        du = rates.at[keep].set(v[keep])
        (_, _, q12, _), _, _, dq12, _ = self._jets(name, u, du, None)
        return q12, dq12

    def phase_inputs(self, x, name, idx):
        """The inputs u (n, k) of phase `name` at its instants idx (positions in the phase), with
        their rates and accelerations: the active leg's six angles (and in SSP the swing leg's),
        from the parameters and the sagittal step."""
        import jax.numpy as jnp

        L = self.layout
        a1, h1, a3, h3 = self.posture_rolls(x)
        ia, ih, iy = leg_index("ankle_roll"), leg_index("hip_roll"), leg_index("hip_yaw")
        rows = self.phase_index[name][idx]
        basis, T = self.poly[name][:, idx], self.durations[name]
        zero2 = jnp.zeros(2)
        if name in ("SSP", "DSP1"):
            t4 = x[L.t4]
            if name == "SSP":
                ends = (jnp.stack([a1, h1]), zero2, jnp.stack([a3, h3]), zero2)
            else:
                ends = (jnp.stack([a3, h3]), zero2, t4[:2], t4[2:])
            roll = polynomial(basis, T, *ends, x[getattr(L, name.lower())].reshape(2, BUMPS))
            q, v, a = self._active_leg(
                "left", rows, {ia: tuple(r[:, 0] for r in roll), ih: tuple(r[:, 1] for r in roll)}
            )
            if name == "DSP1":
                return q, v, a
            if L.stance_degree >= 0:  # a joint design: the stance leg's pitch joints corrected
                pitch = np.array([leg_index(k) for k in STANCE_PITCH])
                C, B = x[L.stance].reshape(len(STANCE_PITCH), L.stance_degree + 1), self.stance_correction[:, idx]
                q, v, a = (arr.at[:, pitch].add(jnp.einsum("nk,jk->nj", B[d], C)) for d, arr in enumerate((q, v, a)))
            # the swing leg: the sagittal swing moved onto the lift-off state (the left leg's at t5,
            # mirrored) and the landing state (the right leg's at t3), plus the correction
            q5, dq5 = self._boundary(x, "t5")
            q3, dq3 = self._boundary(x, "t3")
            start, landing = mirrored(q5[self.cols["left"]]), q3[self.cols["right"]]
            start_rate, landing_rate = mirrored(dq5[self.cols["left"]]), dq3[self.cols["right"]]
            sq, sv, sa = (jnp.asarray(arr[self.phase_index["SSP"]]) for arr in self.pitch["right"])
            gap = jnp.stack([start - sq[0], start_rate - sv[0], landing - sq[-1], landing_rate - sv[-1]], axis=1)
            C = x[L.swing].reshape(6, L.degree + 1)
            H, B = self.blend["SSP"][:, idx], self.correction[:, idx]
            swing = [
                arr[idx] + jnp.einsum("nk,jk->nj", H[d], gap) + jnp.einsum("nk,jk->nj", B[d], C)
                for d, arr in enumerate((sq, sv, sa))
            ]
            return tuple(jnp.concatenate([l_, s_], axis=1) for l_, s_ in zip((q, v, a), swing))
        # DSP2: the right leg, from its state at t4 (by IK in DSP1) to posture 5
        q4, dq4 = self._boundary(x, "t4")
        right = self.cols["right"]
        q4, dq4 = q4[right], dq4[right]
        cols = np.array([ia, ih, iy])
        end = mirrored(jnp.zeros(6).at[ia].set(a1).at[ih].set(h1))[cols]
        fr = polynomial(basis, T, q4[cols], dq4[cols], end, jnp.zeros(3), x[L.dsp2].reshape(3, BUMPS))
        all_q, all_v, _ = (jnp.asarray(arr[self.phase_index["DSP2"]]) for arr in self.pitch["right"])
        q, v, a = (jnp.asarray(arr[rows]) for arr in self.pitch["right"])
        pitch = np.array([leg_index(k) for k in ("hip_pitch", "knee", "ankle_pitch")])
        H = self.blend["DSP2"][:, idx]
        gap = jnp.stack([q4[pitch] - all_q[0, pitch], dq4[pitch] - all_v[0, pitch], jnp.zeros(3), jnp.zeros(3)], axis=1)
        q, v, a = (arr.at[:, pitch].add(jnp.einsum("nk,jk->nj", H[d], gap)) for d, arr in enumerate((q, v, a)))
        return tuple(arr.at[:, cols].set(fr[d]) for d, arr in enumerate((q, v, a)))

    def phase_outputs(self, x, name, idx=None):
        """Phase `name`'s outputs (`_instant`) at its instants idx (all by default), stacked."""
        import jax

        idx = np.arange(len(self.phase_index[name])) if idx is None else np.asarray(idx)
        inputs = self.phase_inputs(x, name, idx)
        return jax.vmap(lambda u, du, dd: self._instant(x, name, u, du, dd))(*inputs)

    def phases(self, x):
        """Every phase's outputs on the Gait's whole grid."""
        return {name: self.phase_outputs(x, name) for name in PHASE_NAMES}

    def phase_columns(self) -> dict:
        """The parameter columns each phase depends on (the rest leave it untouched: the
        polynomials' bumps vanish with their slopes at both ends)."""
        L = self.layout
        cols = lambda *blocks: np.concatenate([np.arange(L.size)[b] for b in blocks])  # noqa: E731
        return {
            "SSP": cols(L.postures, L.ssp, L.stance, L.swing, L.springs),
            "DSP1": cols(L.postures, L.dsp1, L.t4, L.springs),
            "DSP2": cols(L.postures, L.t4, L.dsp2, L.springs),
        }

    # --- cost and constraints -----------------------------------------------------------------
    def _cost_rate(self, name, out):
        import jax.numpy as jnp

        leg = "right" if name == "DSP2" else "left"
        u, w = out["u"], out["dq"][:, self.cols[leg]]
        if self.cost == "electrical":
            return jnp.sum(smooth_supply_power(u - self.back_emf * w, w, self.motor), axis=1)
        return jnp.sum(u**2, axis=1)

    def _wrench_rows(self, F, fz_floor=True):
        """A flat foot's wrench F (n, 6) [m; f] at its ankle (world = the foot's axes): rows >= 0
        (N or N*m): normal force; the centre of pressure inside the sole less the margin, sideways
        and forward (two rows each); friction with the yaw moment, sufficient for forces at the
        sole's corners inside their cones: |f_t| + |m_z - (p_cop x f_t)_z| / r <= 0.95 mu f_z."""
        import jax.numpy as jnp

        mx, my, mz, fx, fy, fz = (F[:, i] for i in range(6))
        h = self.ankle_height
        side, fwd = my + h * fx, mx - h * fy  # -f_z times the CoP's sideways, f_z times its forward offset
        W, Lh = self.half_width - self.margin, self.half_length - self.margin
        cop_x, cop_y = -side / fz, fwd / fz
        ft = jnp.sqrt(fx**2 + fy**2 + 1e-12)
        twist = mz - (cop_x * fy - cop_y * fx)
        r = math.hypot(self.half_width, self.half_length)
        friction = 0.95 * self.mu * fz - ft - jnp.sqrt(twist**2 + 1e-12) / r
        return [fz - self.min_fz, W * fz - side, W * fz + side, Lh * fz - fwd, Lh * fz + fwd, friction]

    def design_rows(self, name) -> np.ndarray:
        """The instants (positions in phase `name`) at which the design evaluates the cost and the
        constraints: every SSP instant; every `dsp_row_stride`-th in double support, both ends kept."""
        n = len(self.phase_index[name])
        if name == "SSP":
            return np.arange(n)
        return np.unique(np.r_[np.arange(0, n, self.options.dsp_row_stride), n - 1])

    def phase_rows(self, x, name):
        """(J of phase `name` (trapezoid on its design instants), its constraint rows g (m,),
        lower (m,), upper (m,)): JAX values, numpy bounds."""
        import jax.numpy as jnp

        idx = self.design_rows(name)
        out = self.phase_outputs(x, name, idx)
        J = jnp.trapezoid(self._cost_rate(name, out), self.gait.time[self.phase_index[name][idx]])
        g, lo, hi = [], [], []

        def add(values, lower, upper):
            g.append(jnp.ravel(values))
            lo.append(np.broadcast_to(lower, values.shape).ravel())
            hi.append(np.broadcast_to(upper, values.shape).ravel())

        leg = "right" if name == "DSP2" else "left"
        lim = self.effort[self.cols[leg]]
        add(out["u"], -lim, lim)
        add(out["q"], self.q_lo, self.q_hi)
        wrenches = [out["F_active"]] + ([] if name == "SSP" else [out["F_passive"]])
        for F in wrenches:  # the per-foot rule at every instant, lift-off included, as the 3D evaluator's
            for row in self._wrench_rows(F):
                add(row, 0.0, np.inf)
        if name == "SSP":
            tol = self.options.passive_torque_tolerance_Nm
            add(out["residual"][:, self.held_swing], -tol, tol)
            inner = self.swing_inner[idx]
            floor = self.clearance * np.sin(np.pi * self.s["SSP"][idx][inner]) ** 2
            add(out["corners_z"][inner] - floor[:, None], 0.0, np.inf)
            add(out["feet_dx"][inner], 2 * self.half_width + self.options.feet_gap_m, np.inf)
        else:
            add(out["stretch"], 0.0, 0.995)
        return J, jnp.concatenate(g), np.concatenate(lo), np.concatenate(hi)

    # --- the 3D plant's coordinates -------------------------------------------------------------
    def plant_motion(self, phases) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Q (N, 19), V (N, 18), A (N, 18)) on the 3D plant of the phases' outputs (numpy), on
        the Gait's grid: the pelvis's quaternion and position, angular velocity and velocity
        (world) and their rates, then the joints."""
        from pydrake.math import RotationMatrix

        plant, model = self.handles.plant, self.handles.model
        joints = [plant.GetJointByName(n, model) for n in self.names]
        jq = np.array([j.position_start() for j in joints])
        jv = np.array([j.velocity_start() for j in joints])
        N = len(self.gait.time)
        Q, V, A = (
            np.zeros((N, plant.num_positions())),
            np.zeros((N, plant.num_velocities())),
            np.zeros((N, plant.num_velocities())),
        )
        for name in PHASE_NAMES:
            out = {k: np.asarray(v) for k, v in phases[name].items() if k != "pelvis"}
            R, p, w, dp, dw, ddp = (np.asarray(a) for a in phases[name]["pelvis"])
            for r, i in enumerate(self.phase_index[name]):
                quat = RotationMatrix(R[r]).ToQuaternion()
                Q[i, :4] = [quat.w(), quat.x(), quat.y(), quat.z()]
                Q[i, 4:7] = p[r]
                Q[i, jq] = out["q"][r]
                V[i, :3] = w[r]
                V[i, 3:6] = dp[r]
                V[i, jv] = out["dq"][r]
                A[i, :3] = dw[r]
                A[i, 3:6] = ddp[r]
                A[i, jv] = out["ddq"][r]
        return Q, V, A
