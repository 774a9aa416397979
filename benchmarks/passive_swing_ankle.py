"""The passive swing ankle's step (configs/readings/passive_swing_ankle.yaml): the solve
`biped-drake optimize --config configs/readings/passive_swing_ankle.yaml [--warm-start W]` runs
(design.optimize, simultaneous, linear springs, free rest angles, seed 0, one start), and, when it
finds no step, where its closest step breaks: the worst violation of each constraint name, the
heel's and the toe's least height above the clearance rule (m) and when, the swing ankle's path
(rad, rad/s) against its rest angle and the landing angle, and the evaluator's verdict on it in
both modes. Writes the closest step's parameters to OUT (.npz).
Usage: python benchmarks/passive_swing_ankle.py [--warm-start W] --out OUT
"""

import argparse
import collections
import time
from pathlib import Path

import numpy as np

from biped_drake.choices import MODES
from biped_drake.config import load_config
from biped_drake.design import optimize
from biped_drake.design.checks.evaluate import evaluate_gait
from biped_drake.design.optimizer.solution import gait_from_shooting
from biped_drake.design.optimizer.step_models import StepModels, StepOptimizationError
from biped_drake.design.optimizer.warm_start import load_warm_start

READING = Path(__file__).resolve().parent.parent / "configs" / "readings" / "passive_swing_ankle.yaml"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--warm-start")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    config = load_config(READING)
    models = StepModels(config)
    t0 = time.perf_counter()
    warm = load_warm_start(args.warm_start) if args.warm_start else None
    try:
        sol = optimize(config, models=models, warm_start=warm, log=lambda m: print(m, flush=True))
        print(f"step found: J {sol.J:.4f} ({time.perf_counter() - t0:.0f} s)")
    except StepOptimizationError as e:
        print(f"no step: {e} ({time.perf_counter() - t0:.0f} s)")
        sol = e.best
    st, x = sol.shooting, sol.x
    np.savez(args.out, x=x, durations=np.array(st.durations))
    J, G, lo, up, names = st.outputs(x[None])
    worst = collections.defaultdict(float)
    for name, v in zip(names, np.maximum(lo - G[0], G[0] - up)):
        worst[name] = max(worst[name], v)
    print(f"J {J[0]:.4f}, durations {st.durations}; worst violations:")
    for name, v in sorted(worst.items(), key=lambda kv: -kv[1])[:6]:
        print(f"  {name}: {v:.3e}")
    k, rest = x[st.layout.k], x[st.layout.rest]
    print(
        f"K ankle/knee/hip {k.round(4)} N*m/rad, rest {rest.round(4)} rad; b_off / K_ankle {st.model.b_off / k[0]:.3f} s"
    )
    print(f"swing ankle at lift-off {st.q1[8]:.4f} rad, at landing (posture 3) {st.q3[8]:.4f} rad")
    ssp = st.phases(x[None])[0]
    m = st.model
    alpha, origins, _ = m.pb.frames(ssp.q[0])
    f = m.foot["right"]
    pitch, z = alpha[:, f], origins[:, f, 1]
    bound = st.clearance * np.sin(np.pi * ssp.time / ssp.time[-1]) ** 2
    for name, e in (("heel", -1), ("toe", 1)):
        c = z + e * m.foot_half * np.sin(pitch) - m.ankle_z * np.cos(pitch) - bound
        i = int(np.argmin(c[1:-1])) + 1
        print(
            f"  {name}: least height above the rule {1e3 * c[i]:.3f} mm at t = {ssp.time[i]:.4f} s (height "
            f"{1e3 * (c[i] + bound[i]):.3f} mm, foot pitch {np.degrees(pitch[i]):.2f} deg)"
        )
    for t in (0.0, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5 * ssp.time[-1], ssp.time[-1]):
        i = int(np.argmin(np.abs(ssp.time - t)))
        print(
            f"  t {ssp.time[i]:.4f} s: ankle {ssp.q[0, i, 8]:.4f} rad, rate {ssp.v[0, i, 8]:+.3f} rad/s, foot pitch "
            f"{np.degrees(pitch[i]):+.2f} deg, ankle {1e3 * (z[i] - m.ankle_z):.3f} mm above its flat height"
        )
    gait = gait_from_shooting(st, x, {"parameters": [float(v) for v in x], "durations_s": list(st.durations)})
    print(f"motors on in SSP / DSP1 / DSP2: {' / '.join(str(int(p.sum())) for p in gait.powered)}")
    for mode in MODES:
        r = evaluate_gait(gait, config, dyn=models.dyn, mode=mode)
        print(
            f"evaluator, {mode}: feasible {r.feasible}, first failing check {r.first_failing_check}, "
            f"clearance {1e3 * r.min_clearance_m:.3f} mm, ZMP margin {1e3 * r.min_zmp_margin_m:.2f} mm, "
            f"passive torque {100 * r.max_passive_torque_ratio:.3f} % of peak"
        )


if __name__ == "__main__":
    main()
