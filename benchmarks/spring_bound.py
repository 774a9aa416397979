"""How much can springs save on the optimal step? J with springs vs without, what the active torque is
made of, and the best any linear springs could do with the trajectory fixed.

On the step optimized from the committed warm start (configs/paper.yaml) this prints:
  1. J = int |tau_active|^2 dt per phase with the designed springs (semi-active) and the same
     motion with the springs removed and every joint powered (J_powered, the `powered` mode's
     feedforward tau - K (theta - rest)); their ratio is what the electrical ratio follows when
     I^2 R dominates;
  2. the spring-less active torque split into its parts (gravity, inertia + Coriolis, joint
     damping), each passed through the same contact-wrench elimination: int part^2 dt alone;
  3. a bound: trajectories and wrenches fixed, the K and rest angle per joint kind (both legs
     equal) that minimize the active J by least squares, ignoring that the same springs must
     also swing the passive leg; free, and with K >= 0.
Usage: python benchmarks/spring_bound.py
"""

from pathlib import Path

import numpy as np

from biped_drake.config import PITCH_JOINTS, load_config
from biped_drake.design.batched.stepmodel import BASE, KIND_INDEX, LEG_COLS
from biped_drake.design.optimizer.simultaneous import optimize_simultaneous
from biped_drake.design.optimizer.step_models import StepModels
from biped_drake.design.optimizer.warm_start import load_warm_start

WARM = Path(__file__).resolve().parent.parent / "configs" / "warm_starts" / "paper_linear.yaml"


def weights(t):
    """Trapezoid weights: int f dt = sum w f."""
    w = np.zeros(len(t))
    dt = np.diff(t)
    w[1:] += 0.5 * dt
    w[:-1] += 0.5 * dt
    return w


def joint_torque_of(model, phase, q, r):
    """Joint torques (N, 6) that a generalized-force row r needs after the feet take their share
    (the same elimination as the step model's: stance wrench in SSP; passive, then active in DSP)."""
    frames = model.pb.frames(q)
    if phase == "SSP":
        J, _ = model.contact_jacobian(q, "left", frames)
        F = np.linalg.solve(np.swapaxes(J[..., :, BASE], -1, -2), r[..., BASE][..., None])[..., 0]
        return r[..., 3:] - np.einsum("...ji,...j->...i", J[..., :, 3:], F)
    active = "left" if phase == "DSP1" else "right"
    passive = "right" if active == "left" else "left"
    cp = LEG_COLS[passive]
    JA, _ = model.contact_jacobian(q, active, frames)
    JP, _ = model.contact_jacobian(q, passive, frames)
    FP = np.linalg.solve(np.swapaxes(JP[..., :, cp], -1, -2), r[..., cp][..., None])[..., 0]
    r = r - np.einsum("...ji,...j->...i", JP, FP)
    FA = np.linalg.solve(np.swapaxes(JA[..., :, BASE], -1, -2), r[..., BASE][..., None])[..., 0]
    return (r - np.einsum("...ji,...j->...i", JA, FA))[..., 3:]


def main():
    config = load_config()
    models = StepModels(config)
    sol = optimize_simultaneous(config, warm_start=load_warm_start(WARM), models=models, log=lambda m: None)
    st, x = sol.shooting, sol.x
    springs = st.spring_arrays(x[None])
    model = st.model
    print(
        f"step: durations {st.durations} s, J = {sol.J:.4f}, K ankle/knee/hip = "
        + "/".join(f"{k:.3f}" for k in x[st.layout.k])
        + " N*m/rad"
    )
    print("1. J per phase (N^2*m^2*s): semi-active (springs, active motors) | powered (no springs, all motors)")
    J_semi = J_pow = 0.0
    parts_total = {}
    fit = [dict(A=np.zeros((2, 2)), b=np.zeros(2), c=0.0) for _ in PITCH_JOINTS]
    for ph in st.phases(x[None]):
        q, v, a = ph.q[0], ph.v[0], ph.a[0]
        w = weights(ph.time)
        tau = np.where(ph.powered, ph.tau[0], 0.0)
        no_spring = tau - springs.torque(ph.q[:, :, 3:])[0]
        js, jp = float(w @ np.sum(tau**2, axis=1)), float(w @ np.sum(no_spring**2, axis=1))
        J_semi, J_pow = J_semi + js, J_pow + jp
        print(f"   {ph.name:5s} {js:.4f} | {jp:.4f}")
        zero = np.zeros_like(v)
        r_g = model.pb.inverse_dynamics(q, zero, zero)
        r_i = model.pb.inverse_dynamics(q, v, a) - r_g
        r_d = np.zeros_like(v)
        r_d[:, 3:] = np.where(ph.powered, model.b_on, model.b_off) * v[:, 3:]
        for name, r in (("gravity", r_g), ("inertia + Coriolis", r_i), ("joint damping", r_d)):
            part = np.where(ph.powered, joint_torque_of(model, ph.name, q, r), 0.0)
            parts_total[name] = parts_total.get(name, 0.0) + float(w @ np.sum(part**2, axis=1))
        for j in np.flatnonzero(ph.powered):
            X = np.stack([q[:, 3 + j], np.ones(len(w))], axis=1)
            f = fit[KIND_INDEX[j]]
            f["A"] += X.T @ (w[:, None] * X)
            f["b"] += X.T @ (w * no_spring[:, j])
            f["c"] += float(w @ no_spring[:, j] ** 2)
    print(f"   total {J_semi:.4f} | {J_pow:.4f}   ratio {J_semi / J_pow:.3f}")
    print("2. the spring-less active torque's parts, each alone: int part^2 dt over the active joints")
    for name, value in parts_total.items():
        print(f"   {name:20s} {value:.4f}")
    print("3. best linear springs with the trajectory fixed (least squares per joint kind):")
    free = nonneg = 0.0
    for kind, f in zip(PITCH_JOINTS, fit):
        p = -np.linalg.solve(f["A"], f["b"])  # tau_active = u + k theta + c, minimize int tau^2
        best = f["c"] + p @ f["A"] @ p + 2 * f["b"] @ p
        free += best
        nonneg += best if p[0] >= 0 else f["c"]
        rest = np.degrees(-p[1] / p[0]) if abs(p[0]) > 1e-12 else float("nan")
        print(f"   {kind:12s} K {p[0]:+.3f} N*m/rad, rest {rest:+.1f} deg: active J {f['c']:.4f} -> {best:.4f}")
    print(
        f"   bound on J_semi / J_powered: {free / J_pow:.3f} (K free), {nonneg / J_pow:.3f} (K >= 0); "
        f"the optimizer's springs: {J_semi / J_pow:.3f}"
    )


if __name__ == "__main__":
    main()
